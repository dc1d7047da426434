"""The model's flat layouts, t, x, u, w and p (docs/model.md section 4), and
the default of every parameter with its source: the one source of every
size, name, block, kind, unit, instance and offset in the project.

`generate.py` writes them to `generated/ir/layout.json`, from which
dfacs-codegen emits the `dfacs-layout` crate (sizes, names, blocks, index
constants, typed views, defaults). A model change is made here (and in
`model.py`) and regenerated; see docs/changing-the-model.md.

A layout is a sequence of blocks and groups. A group repeats its member
blocks once per assembly (assembly i: optical assembly OA_i, its housing and
test mass TM_i), instance after instance; its member names hold `{i}`.
"""

import math

# Block kinds and the suffixes of their entries' names.
SCALAR = "scalar"
VECTOR = "vector"
QUATERNION = "quaternion"  # Hamilton, scalar first
MATRIX3 = "matrix3"  # row-major
SUFFIXES = {
    SCALAR: ("",),
    VECTOR: (".1", ".2", ".3"),
    QUATERNION: (".0", ".1", ".2", ".3"),
    MATRIX3: tuple(f".{r}{c}" for r in "123" for c in "123"),
}

# Admissibility of a parameter block.
FINITE = "finite"  # every entry finite
POSITIVE = "positive"  # every entry finite and > 0
NON_NEGATIVE = "nonnegative"  # every entry finite and >= 0
INERTIA = "inertia"  # symmetric (1e-12 relative) and positive definite

# Assemblies, each an OA with its housing and test mass.
ASSEMBLIES = 2
# The order of the instances in the flat vectors (1-based).
INSTANCE_ORDER = tuple(range(1, ASSEMBLIES + 1))

# The name of the embedded default parameter set.
DEFAULTS_NAME = "taiji"


class Block:
    """A named run of entries: its kind, unit and meaning.

    name: the block's name; in a group, a template with `{i}` (`r_M{i}`).
    key: the name within its group (`r_M`; for parameters, the key in the
        `assemblies` override list); outside groups, the name.
    field: the Rust field of the typed view (default: the key, lower case).
    angles: quaternions only, the name of its three small-angle errors in
        the reduced (linear) state, a template in groups.
    default, source, rule: parameters only: the default's entries (or, in a
        group, a function of the 1-based instance giving them), where the
        value comes from, and which values are admissible.
    """

    def __init__(self, name, kind, unit, doc, *, key=None, field=None, angles=None,
                 default=None, source=None, rule=FINITE):
        if kind not in SUFFIXES:
            raise ValueError(f"{name}: unknown kind {kind!r}")
        if (kind == QUATERNION) != (angles is not None):
            raise ValueError(f"{name}: quaternion blocks, and only they, name their angles")
        self.name, self.kind, self.unit, self.doc = name, kind, unit, doc
        self.key = key or name
        self.field = field or self.key.lower()
        self.angles = angles
        self.default, self.source, self.rule = default, source, rule

    @property
    def len(self):
        return len(SUFFIXES[self.kind])

    def elements(self, name):
        return [name + s for s in SUFFIXES[self.kind]]


class Group:
    """Member blocks repeated per assembly: `field` in the typed view, an
    array of `struct`."""

    def __init__(self, field, struct, doc, members):
        self.field, self.struct, self.doc, self.members = field, struct, doc, members


class Layout:
    """One input of the model functions: its blocks (groups expanded) in order."""

    def __init__(self, name, struct, doc, entries):
        self.name, self.struct, self.doc, self.entries = name, struct, doc, entries
        # (block, instance or None, expanded name) in flat order.
        self.placed = []
        for entry in entries:
            if isinstance(entry, Group):
                for i in INSTANCE_ORDER:
                    for member in entry.members:
                        self.placed.append((member, i, entry, member.name.format(i=i)))
            else:
                self.placed.append((entry, None, None, entry.name))
        self._start = {}
        start = 0
        for block, _, _, name in self.placed:
            if name in self._start:
                raise ValueError(f"{self.name}: two blocks are named {name}")
            self._start[name] = (start, block.len)
            start += block.len
        self.size = start
        self.elements = [e for block, _, _, name in self.placed for e in block.elements(name)]

    def slice(self, vec, name):
        """The entries of the named block of vec."""
        start, n = self._start[name]
        return vec[start:start + n]

    def view(self, vec, matrix):
        """Named access to vec: an attribute per block field (a scalar as
        itself, a 3x3 matrix through `matrix` of its row-major entries), a
        list of such per group, by instance."""
        def shaped(block, name):
            entries = self.slice(vec, name)
            return {SCALAR: lambda: entries[0], MATRIX3: lambda: matrix(entries)}.get(
                block.kind, lambda: entries)()

        view = View()
        for entry in self.entries:
            if isinstance(entry, Group):
                members = []
                for i in range(1, ASSEMBLIES + 1):
                    member = View()
                    for block in entry.members:
                        setattr(member, block.field, shaped(block, block.name.format(i=i)))
                    members.append(member)
                setattr(view, entry.field, members)
            else:
                setattr(view, entry.field, shaped(entry, entry.name))
        return view

    def pack(self, view):
        """The entries of a view like `view`'s, in flat order: the inverse of
        `view` (scalars and vectors as they are, matrices are not packed)."""
        out = []
        for block, instance, group, _ in self.placed:
            owner = view if group is None else getattr(view, group.field)[instance - 1]
            out.append(getattr(owner, block.field))
        return out

    def meta(self):
        """The layout as the IR writes it (codegen/IR.md, `layout.json`)."""
        blocks, start = [], 0
        for block, instance, group, name in self.placed:
            item = {"name": name, "start": start, "len": block.len, "kind": block.kind,
                    "unit": block.unit, "doc": block.doc, "field": block.field}
            if block.angles is not None:
                item["angles"] = block.angles.format(i=instance)
            if group is not None:
                item["member"] = {"group": group.field, "instance": instance, "key": block.key}
            if block.source is not None:
                value = block.default(instance) if instance is not None else block.default
                value = [float(v) for v in value]
                if len(value) != block.len:
                    raise ValueError(f"{name}: default has {len(value)} entries for {block.len}")
                item["param"] = {"rule": block.rule, "source": block.source, "default": value}
            blocks.append(item)
            start += block.len
        groups = [{"field": g.field, "struct": g.struct, "doc": g.doc,
                   "members": [m.key for m in g.members]}
                  for g in self.entries if isinstance(g, Group)]
        return {"name": self.name, "struct": self.struct, "doc": self.doc, "size": self.size,
                "elements": list(self.elements), "blocks": blocks, "groups": groups}


class View:
    """A block's value per field; a list of such per group."""


def _diag(a, b, c):
    return [a, 0.0, 0.0, 0.0, b, 0.0, 0.0, 0.0, c]


def _scaled(rows, factor):
    return [v * factor for row in rows for v in row]


TIME = Layout("t", None, "Time [s].", [Block("t", SCALAR, "s", "time")])

STATE = Layout("x", "State", "The relative state (docs/model.md section 4).", [
    Block("r_s", VECTOR, "m", "spacecraft CoM from the virtual formation centre, FRF"),
    Block("v_s", VECTOR, "m/s", "time derivative of r_s in FRF"),
    Block("q_s", QUATERNION, "1", "attitude of SRF relative to FRF (gives T_S^C)",
          angles="dth_s"),
    Block("w_s", VECTOR, "rad/s", "angular velocity of SRF relative to FRF, SRF"),
    Group("tm", "TestMass", "test mass TM_i, relative to its optical assembly frame ORF_i", [
        Block("r_M{i}", VECTOR, "m", "TM centre of mass from the housing centre, ORF_i",
              key="r_M"),
        Block("v_M{i}", VECTOR, "m/s", "time derivative of r_M in ORF_i", key="v_M"),
        Block("q_M{i}", QUATERNION, "1", "attitude of MRF_i relative to ORF_i (gives T_M^O)",
              key="q_M", angles="dth_M{i}"),
        Block("w_M{i}", VECTOR, "rad/s", "angular velocity of MRF_i relative to ORF_i, MRF_i",
              key="w_M"),
    ]),
    Group("oa", "Joint", "the joint of optical assembly OA_i about the pivot axis S3 = O3", [
        Block("zeta{i}", SCALAR, "rad", "OA angle from its nominal gamma_i0", key="zeta"),
        Block("dzeta{i}", SCALAR, "rad/s", "rate of zeta", key="dzeta"),
    ]),
])

CONTROL = Layout("u", "Control", "The control input (docs/model.md section 4).", [
    Block("F_T", VECTOR, "N", "thrust force on the spacecraft, SRF"),
    Block("M_T", VECTOR, "N m", "thrust torque on the spacecraft about its CoM, SRF"),
    Group("tm", "TestMassActuation", "electrostatic actuation of TM_i", [
        Block("F_E{i}", VECTOR, "N", "electrostatic force on TM_i, ORF_i", key="F_E"),
        Block("M_E{i}", VECTOR, "N m", "electrostatic torque on TM_i about its CoM, ORF_i",
              key="M_E"),
    ]),
    Group("oa", "JointDrive", "the drive motor of OA_i", [
        Block("tau_{i}", SCALAR, "N m", "drive-motor torque on OA_i about the pivot axis",
              key="tau"),
    ]),
])

DISTURBANCE = Layout("w", "Disturbance",
                     "The disturbance input: external loads, with no reaction on the spacecraft "
                     "(docs/model.md section 4).", [
    Block("F_DS", VECTOR, "N", "disturbance force on the spacecraft, SRF"),
    Block("M_DS", VECTOR, "N m", "disturbance torque on the spacecraft about its CoM, SRF"),
    Group("tm", "TestMassDisturbance", "external loads on TM_i", [
        Block("F_DM{i}", VECTOR, "N", "disturbance force on TM_i, ORF_i", key="F_DM"),
        Block("M_DM{i}", VECTOR, "N m", "disturbance torque on TM_i about its CoM, ORF_i",
              key="M_DM"),
    ]),
    Group("oa", "JointDisturbance", "external torque on OA_i", [
        Block("tau_D{i}", SCALAR, "N m", "disturbance torque on OA_i about the pivot axis",
              key="tau_D"),
    ]),
])

# The LISA Pathfinder pre-flight stiffness of TM1 (ltp_parameters.m,
# EOM_TM1_STIFF_*), per unit mass or inertia (docs/parameters.md); the
# default scales them by m_M and J_M.
K_TT = [[1.935e-6, 1.2716e-7, 1.2716e-7],
        [1.2716e-7, 2.8115e-6, 1.2716e-7],
        [1.2716e-7, 1.2716e-7, 4.6759e-6]]
K_RT = [[4.0031e-10, 3.4003e-9, 2.4003e-9],
        [3.4003e-9, 4.0031e-10, 1.4003e-9],
        [2.4003e-9, 1.4003e-9, 4.0031e-10]]
K_TR = [[2.4572e-6, 1.0851e-5, 7.4482e-6],
        [1.0851e-5, 2.4572e-6, 5.4682e-6],
        [7.4642e-6, 5.4062e-6, 2.4572e-6]]
K_RR = [[5.456e-6, 5.6515e-8, 5.6515e-8],
        [5.6515e-8, 5.3478e-6, 5.6515e-8],
        [5.6515e-8, 5.6515e-8, 3.9735e-6]]
M_M = 1.96
J_M = 6.912e-4
# 0.1 cos(pi/6) and 0.1 sin(pi/6) as binary64, spelt out so that the default
# does not depend on a platform's cos and sin.
PIVOT_X, PIVOT_Y = 0.08660254037844388, 0.049999999999999996
# +-30 deg as fl(fl(pi)/6), one ulp below the correctly rounded pi/6 (the
# value the test vectors use).
GAMMA_0 = {1: math.pi / 6, 2: -math.pi / 6}
LPF_STIFFNESS = "LPF pre-flight TM1 model, ltp_parameters.m EOM_TM1_STIFF_*"


PARAMS = Layout("p", "Params", "The runtime parameters (docs/model.md section 4; defaults and "
                "sources in docs/parameters.md).", [
    Block("mu", SCALAR, "m^3/s^2", "the Sun's gravitational parameter",
          default=[1.32712440018e20], source="DE-series GM_sun", rule=POSITIVE),
    Block("a", SCALAR, "m", "radius of the virtual centre's circular orbit",
          default=[1.495978707e11], source="IAU 2012 astronomical unit", rule=POSITIVE),
    Block("L", SCALAR, "m", "arm length; the formation radius is L/sqrt(3)", field="arm_length",
          default=[3.0e9], source="Taiji arm length", rule=POSITIVE),
    Block("theta_L0", SCALAR, "rad", "T_L^I = R3(theta_L0 + n t)",
          default=[0.0], source="spacecraft 1 at t = 0 (docs/model.md section 8)"),
    Block("psi_0", SCALAR, "rad", "T_C^L = P R3(psi_0 + n t)",
          default=[0.0], source="spacecraft 1 at t = 0 (docs/model.md section 8)"),
    Block("m_S", SCALAR, "kg", "spacecraft mass, both optical assemblies included",
          default=[422.7], source="LPF", rule=POSITIVE),
    Block("J_S", MATRIX3, "kg m^2", "spacecraft inertia about its CoM, SRF",
          default=_diag(202.5, 209.7, 191.7), source="LPF", rule=INERTIA),
    Block("m_M", SCALAR, "kg", "test-mass mass (both test masses)",
          default=[M_M], source="LPF, 46 mm Au-Pt cube", rule=POSITIVE),
    Block("J_M", MATRIX3, "kg m^2", "test-mass inertia about its CoM, MRF",
          default=_diag(J_M, J_M, J_M), source="LPF, m s^2 / 6", rule=INERTIA),
    Group("assemblies", "Assembly", "optical assembly OA_i with its housing and TM_i", [
        Block("oa{i}.b_S", VECTOR, "m", "pivot position from the spacecraft CoM, SRF", key="b_S",
              default=lambda i: [PIVOT_X, {1: PIVOT_Y, 2: -PIVOT_Y}[i], 0.0],
              source="assumed: 0.10 m along the nominal telescope direction "
                     "(LPF housings sit 0.183 m from the CoM)"),
        Block("oa{i}.b_M", VECTOR, "m", "housing centre from the pivot, ORF_i", key="b_M",
              default=lambda i: [0.1, 0.0, 0.0], source="assumed"),
        Block("oa{i}.gamma0", SCALAR, "rad", "nominal OA angle: T_O^S = R3(gamma_i0 + zeta_i)",
              key="gamma0", default=lambda i: [GAMMA_0[i]],
              source="LISA instrument convention, +-30 deg"),
        Block("oa{i}.J_OA", MATRIX3, "kg m^2", "OA inertia about the pivot, ORF_i", key="J_OA",
              default=lambda i: _diag(0.5, 3.3, 3.3),
              source="assumed: about 40 kg, 0.5 m long", rule=INERTIA),
        Block("oa{i}.k_p", SCALAR, "N m/rad", "flexure stiffness of the joint", key="k_p",
              default=lambda i: [0.01], source="assumed", rule=NON_NEGATIVE),
        Block("oa{i}.c_p", SCALAR, "N m s/rad", "flexure damping of the joint", key="c_p",
              default=lambda i: [0.0], source="assumed", rule=NON_NEGATIVE),
        Block("oa{i}.S_TT", MATRIX3, "N/m",
              "force per TM displacement, ORF_i (eq. 21; positive destabilises)", key="S_TT",
              default=lambda i: _scaled(K_TT, M_M), source=f"{LPF_STIFFNESS}, times m_M"),
        Block("oa{i}.S_RT", MATRIX3, "N/rad", "force per TM small angle (eq. 21)", key="S_RT",
              default=lambda i: _scaled(K_RT, M_M), source=f"{LPF_STIFFNESS}, times m_M"),
        Block("oa{i}.S_TR", MATRIX3, "N m/m", "torque per TM displacement (eq. 21)", key="S_TR",
              default=lambda i: _scaled(K_TR, J_M), source=f"{LPF_STIFFNESS}, times J_M"),
        Block("oa{i}.S_RR", MATRIX3, "N m/rad", "torque per TM small angle (eq. 21)",
              key="S_RR", default=lambda i: _scaled(K_RR, J_M),
              source=f"{LPF_STIFFNESS}, times J_M"),
        Block("oa{i}.D_TT", MATRIX3, "N s/m", "force per TM velocity (eq. 21)", key="D_TT",
              default=lambda i: [0.0] * 9, source="gas damping is negligible; models set it to 0"),
        Block("oa{i}.D_RR", MATRIX3, "N m s/rad", "torque per TM angle rate dtheta (eq. 21)",
              key="D_RR", default=lambda i: [0.0] * 9,
              source="gas damping is negligible; models set it to 0"),
    ]),
])

INPUTS = (TIME, STATE, CONTROL, DISTURBANCE, PARAMS)

for _layout in INPUTS:
    for _block, _, _, _name in _layout.placed:
        if (_layout is PARAMS) != (_block.source is not None):
            raise ValueError(f"{_name}: every parameter, and only a parameter, has a default "
                             "and a source")
