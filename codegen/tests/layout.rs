//! The layout reader rejects every inconsistent layout with a one-line
//! message naming the vector and block, so that the emitted views, tables
//! and defaults cannot disagree with each other.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test helpers outside #[test] functions: a failed test is a panic"
)]

use dfacs_codegen::layout::{self, Kind, Rule};
use serde_json::{Value, json};

fn toy() -> Value {
    serde_json::from_str(include_str!("fixtures/ir/layout.json")).unwrap()
}

fn parse(value: &Value) -> Result<layout::Layout, String> {
    layout::parse(&serde_json::to_vec(value).unwrap()).map_err(|e| e.to_string())
}

fn assert_rejected(value: &Value, needle: &str) {
    match parse(value) {
        Ok(_) => panic!("accepted: {value}"),
        Err(message) => {
            assert!(!message.contains('\n'), "not one line: {message}");
            assert!(message.contains(needle), "{message:?} lacks {needle:?}");
        }
    }
}

#[test]
fn accepts_the_toy() {
    let l = parse(&toy()).expect("valid");
    assert_eq!((l.assemblies, l.defaults_name.as_str()), (2, "toy"));
    let x = &l.vectors[1];
    assert_eq!(x.struct_name.as_deref(), Some("State"));
    assert_eq!(x.blocks[1].member.as_ref().map(|m| m.instance), Some(2));
    let p = &l.vectors[2];
    let param = p.blocks[1].param.as_ref().expect("a default");
    assert_eq!(
        (param.rule, param.default.as_slice()),
        (Rule::Positive, &[0.5][..])
    );
    assert_eq!(p.blocks[0].kind, Kind::Scalar);
}

/// The toy with `patch` applied at the block `block` of vector `vector`.
fn with_block(vector: usize, block: usize, key: &str, value: Value) -> Value {
    let mut l = toy();
    l["vectors"][vector]["blocks"][block][key] = value;
    l
}

#[test]
fn rejects_blocks_that_disagree_with_their_kind_or_entries() {
    assert_rejected(
        &with_block(1, 2, "kind", json!("vector")),
        "vector \"x\": block \"b\": start 2 and len 1 must be 2 and 3",
    );
    assert_rejected(
        &with_block(1, 2, "kind", json!("tensor")),
        "unknown variant `tensor`",
    );
    assert_rejected(
        &with_block(1, 2, "name", json!("c")),
        "block \"c\": entry \"b\" should be named \"c\"",
    );
    assert_rejected(
        &with_block(1, 2, "angles", json!("dth")),
        "only a quaternion names small angles",
    );
    assert_rejected(
        &with_block(1, 2, "field", json!("B")),
        "field \"B\" is not a lower-case",
    );
    assert_rejected(
        &with_block(1, 2, "unit", json!("m\n")),
        "unit has control characters",
    );
    let mut l = toy();
    l["vectors"][1]["size"] = json!(4);
    assert_rejected(&l, "3 element names for size 4");
}

#[test]
fn rejects_broken_groups() {
    let member = |group: &str, instance: u64, key: &str| json!({"group": group, "instance": instance, "key": key});
    assert_rejected(
        &with_block(1, 0, "member", member("springs", 1, "a")),
        "member of \"springs\", which is not a group",
    );
    assert_rejected(
        &with_block(1, 0, "member", member("masses", 3, "a")),
        "instance 3 out of 1..=2",
    );
    assert_rejected(
        &with_block(1, 0, "member", member("masses", 2, "a")),
        "group \"masses\": member \"a\" instance 2 given twice",
    );
    assert_rejected(
        &with_block(1, 0, "member", member("masses", 1, "c")),
        "key \"c\" is not a member of \"masses\"",
    );
    assert_rejected(
        &with_block(1, 1, "field", json!("other")),
        "the instances of member \"a\" differ in field, kind or unit",
    );
    // A plain block with a group's field.
    assert_rejected(
        &with_block(1, 2, "field", json!("masses")),
        "two fields are named \"masses\"",
    );
    let mut l = toy();
    l["assemblies"] = json!(3);
    assert_rejected(&l, "member \"a\" has 2 instances, not 3");
    l["assemblies"] = json!(0);
    assert_rejected(&l, "assemblies is 0");
    let mut l = toy();
    l["vectors"][1]["groups"][0]["struct"] = json!("Block");
    assert_rejected(
        &l,
        "group struct \"Block\" is not an upper-camel-case Rust type name",
    );
}

#[test]
fn rejects_bad_defaults() {
    let param = |bits: &str, value: &str, rule: &str| json!({"rule": rule, "source": "toy", "default_bits": [bits], "default": [value]});
    assert_rejected(
        &with_block(2, 0, "param", param("4010000000000000", "5.0", "finite")),
        "value \"5.0\" disagrees with bits 4010000000000000",
    );
    assert_rejected(
        &with_block(2, 0, "param", param("7ff0000000000000", "inf", "finite")),
        "default inf is not finite",
    );
    assert_rejected(
        &with_block(2, 0, "param", param("4010000000000000", "4.0", "inertia")),
        "the inertia rule applies to 3x3 matrices only",
    );
    let mut no_source = with_block(2, 0, "param", param("4010000000000000", "4.0", "finite"));
    no_source["vectors"][2]["blocks"][0]["param"]["source"] = json!(" ");
    assert_rejected(&no_source, "a parameter names the source of its default");
    let mut partial = toy();
    partial["vectors"][2]["blocks"][1]
        .as_object_mut()
        .unwrap()
        .remove("param");
    assert_rejected(&partial, "defaults are given for 1 of 2 blocks");
    let mut twice = toy();
    twice["vectors"][1]["blocks"][2]["param"] = json!({"rule": "finite", "source": "toy", "default_bits": ["0000000000000000"], "default": ["0.0"]});
    assert_rejected(&twice, "defaults are given for 1 of 3 blocks");
}

#[test]
fn rejects_clashing_names_across_vectors() {
    let mut l = toy();
    l["vectors"][2]["struct"] = json!("State");
    assert_rejected(&l, "two typed views are named \"State\"");
    let mut l = toy();
    l["vectors"][2]["name"] = json!("x");
    assert_rejected(&l, "two vectors are named \"x\"");
    let mut l = toy();
    l["format"] = json!("dfacs-ir");
    assert_rejected(&l, "format is \"dfacs-ir\", expected \"dfacs-layout\"");
}
