//! Which blocks of the generated layout the hand-written physics (the
//! [`reference`](crate::reference) and the [`absolute`](crate::absolute)
//! arbiter) implements. A term added in `derive/` alone (a new force with
//! its parameter and input) reaches the generated model at once, but not
//! these independent implementations: they refuse, naming the blocks,
//! rather than leave the term out silently (docs/changing-the-model.md).

use core::fmt;

use crate::blocks::{Block, P, U, W, X};
use crate::error::{Classified, Kind};

/// What the hand-written physics reads of each vector: a top-level block
/// by its name, a member of a group (every instance) as `group.key`.
const IMPLEMENTED: [(&str, &[Block], &[&str]); 4] = [
    (
        "x",
        &X,
        &[
            "r_s", "v_s", "q_s", "w_s", "tm.r_M", "tm.v_M", "tm.q_M", "tm.w_M", "oa.zeta",
            "oa.dzeta",
        ],
    ),
    ("u", &U, &["F_T", "M_T", "tm.F_E", "tm.M_E", "oa.tau"]),
    ("w", &W, &["F_DS", "M_DS", "tm.F_DM", "tm.M_DM", "oa.tau_D"]),
    (
        "p",
        &P,
        &[
            "mu",
            "a",
            "L",
            "theta_L0",
            "psi_0",
            "m_S",
            "J_S",
            "m_M",
            "J_M",
            "assemblies.b_S",
            "assemblies.b_M",
            "assemblies.gamma0",
            "assemblies.J_OA",
            "assemblies.k_p",
            "assemblies.c_p",
            "assemblies.S_TT",
            "assemblies.S_RT",
            "assemblies.S_TR",
            "assemblies.S_RR",
            "assemblies.D_TT",
            "assemblies.D_RR",
        ],
    ),
];

/// The layout's blocks that the hand-written physics does not implement.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Unimplemented {
    /// What refused: "the reference", "the absolute path".
    pub by: &'static str,
    /// The blocks, as `w.E_1`, in layout order.
    pub blocks: Vec<String>,
}

impl fmt::Display for Unimplemented {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} does not implement {} of the generated layout (added in derive/ only; \
             see docs/changing-the-model.md)",
            self.by,
            self.blocks.join(", ")
        )
    }
}

impl std::error::Error for Unimplemented {}

impl Classified for Unimplemented {
    fn kind(&self) -> Kind {
        Kind::Input
    }
}

/// Ok when the hand-written physics implements every block of the layout;
/// else the blocks it does not, attributed to `by`.
pub fn check(by: &'static str) -> Result<(), Unimplemented> {
    let blocks: Vec<String> = IMPLEMENTED
        .iter()
        .flat_map(|(vector, layout, known)| {
            layout
                .iter()
                .filter(|b| !known.contains(&key(b).as_str()))
                .map(move |b| format!("{vector}.{}", b.name))
        })
        .collect();
    if blocks.is_empty() {
        Ok(())
    } else {
        Err(Unimplemented { by, blocks })
    }
}

fn key(block: &Block) -> String {
    match &block.member {
        Some(m) => format!("{}.{}", m.group, m.key),
        None => block.name.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_layout_is_implemented_and_a_new_block_is_named() {
        assert_eq!(check("the reference"), Ok(()));
        let known = IMPLEMENTED.iter().map(|(_, _, k)| k.len()).sum::<usize>();
        let groups = X
            .iter()
            .chain(&U)
            .chain(&W)
            .chain(&P)
            .filter(|b| b.member.is_none_or(|m| m.instance == 1))
            .count();
        assert_eq!(known, groups, "every listed block is one of the layout");
        let e = Unimplemented {
            by: "the reference",
            blocks: vec!["w.E_1".into(), "p.q_1".into()],
        };
        assert!(
            e.to_string()
                .starts_with("the reference does not implement w.E_1, p.q_1")
        );
    }
}
