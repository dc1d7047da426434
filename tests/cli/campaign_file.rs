//! `dfacs campaign run` at the door: what the campaign file's reader
//! refuses (issue 28, rules 3 and 4) is refused before any run, with exit
//! status 2, one line naming the file's field, and no folder made; the
//! README's own example target flies.

use crate::common;

use common::campaign::campaign_in;
use common::{assert_refusal, path};

/// The shipped campaign with its dispersions replaced by `tables` and its
/// span by `span`, written into `dir`.
fn campaign_with(dir: &std::path::Path, span: &str, tables: &str) -> std::path::PathBuf {
    campaign_in(dir, 2, |text| {
        let head = text.split("[[dispersion]]").next().expect("a head");
        format!(
            "{}\n{tables}",
            head.replace("span = 3600.0", &format!("span = {span}"))
        )
    })
}

#[test]
fn what_the_campaign_file_cannot_fly_is_refused_before_any_run() {
    let tmp = tempfile::tempdir().expect("tmp");
    let table = |target: &str, rest: &str| format!("[[dispersion]]\ntarget = \"{target}\"\n{rest}");
    let m_s = |rest: &str| table("params.m_S", &format!("unit = \"kg\"\n{rest}"));
    for (span, tables, needle) in [
        // Rule 3: a lognormal that can draw +inf.
        (
            "60.0",
            m_s("distribution = \"lognormal\"\nsigma_log = 100.0\n"),
            "dispersion[0] (params.m_S): params.m_S's draws reach",
        ),
        // Rule 3: one target under two names.
        (
            "60.0",
            table("sensor[00].seed", "distribution = \"seed\"\n"),
            "write the index `00` as `0`",
        ),
        (
            "60.0",
            format!(
                "{}{}",
                table("noise.seed", "distribution = \"seed\"\n"),
                table("noise.seed", "distribution = \"seed\"\n")
            ),
            "disperses what dispersion[0] (noise.seed) does",
        ),
        // Rule 4: an inertia list's entry that is not positive definite.
        (
            "60.0",
            table(
                "params.J_S",
                "unit = \"kg m^2\"\ndistribution = \"list\"\nvalues = [[[1.0, 2.0, 0.0], \
                 [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]]]\n",
            ),
            "(params.J_S): values[0]: parameter `J_S` is not positive definite",
        ),
        // Rule 4: a key of another distribution.
        (
            "60.0",
            m_s("distribution = \"lognormal\"\nsigma_log = 0.1\nsigma = 0.5\n"),
            "`sigma` is no key of a lognormal dispersion",
        ),
        // Rule 4, messages: the campaign file's own field, not `null` in the scenario's.
        (
            "inf",
            String::new(),
            "campaign.toml: span: must be positive and finite, got inf",
        ),
        (
            "60.0",
            m_s("distribution = \"normal\"\nsigma = \"wide\"\n"),
            "dispersion[0].sigma: invalid type: string \"wide\", expected a number",
        ),
    ] {
        let file = campaign_with(tmp.path(), span, &tables);
        let out = tmp.path().join("never");
        let refusal = common::outcome(common::dfacs(&[
            "campaign",
            "run",
            path(&file),
            "-o",
            path(&out),
        ]));
        assert_refusal(refusal, 2, needle, needle);
        assert!(!out.exists(), "{needle}: no folder is made");
    }
}

/// Rule 4: `params.assemblies[0].k_p` dispersed alone (the README's
/// example) flies, its nominal value in the design's parameters.
#[test]
fn an_assembly_member_dispersed_alone_flies() {
    let tmp = tempfile::tempdir().expect("tmp");
    let file = campaign_with(
        tmp.path(),
        "60.0",
        "[[dispersion]]\ntarget = \"params.assemblies[0].k_p\"\nunit = \"N m/rad\"\n\
         distribution = \"lognormal\"\nsigma_log = 0.2\n",
    );
    let out = tmp.path().join("flown");
    let report = common::dfacs_ok(&["campaign", "run", path(&file), "-o", path(&out)]);
    assert!(report.contains("of 2 runs pass"), "{report}");
    let csv = std::fs::read_to_string(out.join("summary.csv")).expect("summary.csv");
    assert!(
        csv.lines()
            .next()
            .is_some_and(|h| h.contains("params.assemblies[0].k_p [N m/rad]")),
        "{csv}"
    );
}
