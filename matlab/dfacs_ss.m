function sys = dfacs_ss(S, form)
%DFACS_SS  The linear model of `dfacs linearize` as a state-space object.
%   S = load('linear.mat'); sys = dfacs_ss(S) is the continuous model
%       d(dx)/dt = A dx + [B E] [du; dw],   y = C dx + [D 0] [du; dw]
%   (the affine term S.c, which ss cannot hold, stays in S), with the
%   state, input and output names, the input groups 'controls',
%   'disturbances' and one per block of u and w (F_T, ..., tau_D2) and, in
%   MATLAB, the units. dfacs_ss(S, 'discrete') is the zero-order-hold form
%   with sample time S.Ts. Names are signal names: the model's element
%   names with every character other than a letter, digit or _ written
%   as _ (F_T.1 is F_T_1). Written by dfacs linearize beside linear.mat;
%   runs in MATLAB (Control System Toolbox) and GNU Octave (control).
  if nargin < 2
    form = 'continuous';
  end
  nu = numel(S.input_names);
  nw = numel(S.disturbance_names);
  ny = numel(S.output_names);
  switch form
    case 'continuous'
      sys = ss(S.A, [S.B, S.E], S.C, [S.D, zeros(ny, nw)]);
    case 'discrete'
      sys = ss(S.Ad, [S.Bd, S.Ed], S.C, [S.D, zeros(ny, nw)], S.Ts);
    otherwise
      error('dfacs_ss: form is ''continuous'' or ''discrete'', got ''%s''', form);
  end
  sys.StateName = S.state_names(:);
  sys.InputName = [S.input_names(:); S.disturbance_names(:)];
  sys.OutputName = S.output_names(:);
  groups = struct('controls', 1:nu, 'disturbances', nu + (1:nw));
  of = S.input_group_of(:)';
  for g = 1:numel(S.input_group_names)
    groups.(S.input_group_names{g}) = find(of == g);
  end
  sys.InputGroup = groups;
  if ~exist('OCTAVE_VERSION', 'builtin')
    % MATLAB keeps units; Octave's control package has no such properties.
    sys.StateUnit = S.state_units(:);
    sys.InputUnit = [S.input_units(:); S.disturbance_units(:)];
    sys.OutputUnit = S.output_units(:);
  end
end
