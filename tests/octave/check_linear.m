% Reads DIR/linear.mat through dfacs_ss.m and prints what the model holds,
% one fact a line, for tests/interfaces/octave.rs to compare with `dfacs linearize`:
% its names, groups and poles. Run as: octave --eval "check_linear('DIR')".
function check_linear(dir)
  pkg load control;
  addpath(dir);
  S = load(fullfile(dir, 'linear.mat'));
  sys = dfacs_ss(S);
  sysd = dfacs_ss(S, 'discrete');
  printf('program %s %s\n', S.program, S.program_version);
  printf('model %s\n', S.model_derive_sha256);
  printf('sample_time %.17g\n', sysd.Ts);
  for k = 1:numel(sys.StateName)
    printf('state %s\n', sys.StateName{k});
  end
  for k = 1:numel(sys.InputName)
    printf('input %s\n', sys.InputName{k});
  end
  for k = 1:numel(sys.OutputName)
    printf('output %s\n', sys.OutputName{k});
  end
  groups = sys.InputGroup;
  names = fieldnames(groups);
  for k = 1:numel(names)
    printf('group %s%s\n', names{k}, sprintf(' %d', groups.(names{k})));
  end
  p = eig(sys.a);
  for k = 1:numel(p)
    printf('pole %.17g %.17g\n', real(p(k)), imag(p(k)));
  end
end
