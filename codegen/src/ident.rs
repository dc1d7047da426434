//! Rust identifiers made from IR names.

use crate::error::{Error, bail};

/// Checks that `name` can be used as is as a Rust value, module or
/// parameter name: lower snake case, not a keyword, not `_`.
pub fn check_snake(what: &str, name: &str) -> Result<(), Error> {
    let lower = |c: char| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_';
    if name.is_empty()
        || !name.chars().all(lower)
        || name.starts_with(|c: char| c.is_ascii_digit())
        || name == "_"
        || syn::parse_str::<syn::Ident>(name).is_err()
    {
        bail!("{what} {name:?} is not a lower-case Rust identifier");
    }
    Ok(())
}

/// Checks that `name` can be used as is as a Rust type name: upper camel
/// case (an upper-case ASCII letter, then letters and digits), not a type
/// the generated code uses itself.
pub fn check_camel(what: &str, name: &str) -> Result<(), Error> {
    const TAKEN: &[&str] = &[
        "Self", "Option", "Some", "None", "Block", "Kind", "Member", "Rule",
    ];
    if !name.starts_with(|c: char| c.is_ascii_uppercase())
        || !name.chars().all(|c| c.is_ascii_alphanumeric())
        || TAKEN.contains(&name)
    {
        bail!("{what} {name:?} is not an upper-camel-case Rust type name of its own");
    }
    Ok(())
}

/// The constant name of an element or block name: upper case, `.` → `_`,
/// e.g. `J_S.12` → `J_S_12`.
pub fn constant(name: &str) -> Result<String, Error> {
    let ident: String = name
        .chars()
        .map(|c| {
            if c == '.' {
                '_'
            } else {
                c.to_ascii_uppercase()
            }
        })
        .collect();
    if ident.is_empty()
        || ident.starts_with(|c: char| c.is_ascii_digit())
        || ident == "_"
        || !ident.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        || syn::parse_str::<syn::Ident>(&ident).is_err()
    {
        bail!("name {name:?} does not make a Rust constant name (got {ident:?})");
    }
    Ok(ident)
}

/// Whether `name` looks like a work register of the emitted code (`w12`).
pub fn is_register_name(name: &str) -> bool {
    name.strip_prefix('w')
        .is_some_and(|digits| !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snake() {
        assert!(check_snake("input", "x").is_ok());
        assert!(check_snake("input", "jac_x").is_ok());
        for bad in ["", "X", "1x", "_", "fn", "self", "a.b", "a-b"] {
            assert!(check_snake("input", bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn constants() {
        assert_eq!(constant("r_s.1").as_deref(), Ok("R_S_1"));
        assert_eq!(constant("J_S.12").as_deref(), Ok("J_S_12"));
        assert_eq!(constant("oa1.k_p").as_deref(), Ok("OA1_K_P"));
        for bad in ["", "1a", "_", "a b", "é"] {
            assert!(constant(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn camel() {
        assert!(check_camel("struct", "State").is_ok());
        assert!(check_camel("struct", "TestMass2").is_ok());
        for bad in ["", "state", "Test_Mass", "Self", "Block", "Ä"] {
            assert!(check_camel("struct", bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn registers() {
        assert!(is_register_name("w0"));
        assert!(is_register_name("w123"));
        assert!(!is_register_name("w"));
        assert!(!is_register_name("w_1"));
        assert!(!is_register_name("x1"));
    }
}
