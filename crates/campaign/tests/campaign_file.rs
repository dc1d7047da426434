//! The campaign file's reader: what a campaign disperses is checked whole
//! before any run (rules 3 and 4 of issue 28), and its refusals name the
//! file, the dispersion and the field, with numbers written short.
#![allow(
    clippy::expect_used,
    clippy::unwrap_used,
    clippy::panic,
    reason = "a test fails by panicking"
)]

use dfacs_campaign::Campaign;
use dfacs_test_support::campaign::campaign_in;

/// The shipped campaign with its dispersions replaced by `tables` (TOML,
/// `[[dispersion]]` tables) and `edit` applied to the rest, loaded.
fn load_with(tables: &str, edit: impl Fn(String) -> String) -> Result<Campaign, String> {
    let tmp = tempfile::tempdir().expect("tmp");
    let file = campaign_in(tmp.path(), 4, |text| {
        let head = text
            .split("[[dispersion]]")
            .next()
            .expect("a head")
            .to_owned();
        format!("{}\n{tables}", edit(head))
    });
    Campaign::load(&file).map_err(|e| e.to_string())
}

fn refusal(tables: &str) -> String {
    match load_with(tables, |t| t) {
        Ok(_) => panic!("accepted:\n{tables}"),
        Err(m) => m,
    }
}

/// That `message` names every one of `needles`, and no number longer
/// than 24 characters (a shortest round-trip or exponent form).
fn assert_names(message: &str, needles: &[&str]) {
    for needle in needles {
        assert!(
            message.contains(needle),
            "{message:?} should name {needle:?}"
        );
    }
    let longest = message
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(longest <= 24, "a long number in {message:?}");
}

/// Rule 3: a distribution whose draws can overflow (a lognormal with a
/// large `sigma_log` draws `+inf`, which a run file writes as `null`) is
/// refused before any run, naming the target and the reach.
#[test]
fn a_distribution_that_can_overflow_is_refused_before_any_run() {
    for (tables, target) in [
        (
            "[[dispersion]]\ntarget = \"params.m_S\"\nunit = \"kg\"\ndistribution = \"lognormal\"\n\
             sigma_log = 100.0\n",
            "params.m_S",
        ),
        (
            "[[dispersion]]\ntarget = \"initial.r_M1\"\nunit = \"m\"\ndistribution = \"normal\"\n\
             sigma = 1e308\n",
            "initial.r_M1",
        ),
        (
            "[[dispersion]]\ntarget = \"initial.r_M1\"\nunit = \"m\"\ndistribution = \"uniform\"\n\
             low = -1e308\nhigh = 1e308\n",
            "initial.r_M1[0]",
        ),
    ] {
        let message = refusal(tables);
        assert_names(&message, &[target, "reach"]);
    }
    // Within the bound the draws stay finite: a wide lognormal is flown.
    load_with(
        "[[dispersion]]\ntarget = \"params.m_S\"\nunit = \"kg\"\ndistribution = \"lognormal\"\n\
         sigma_log = 5.0\n",
        |t| t,
    )
    .expect("a wide lognormal that cannot overflow");
}

/// Rule 3: one target, one spelling: `[01]`, `[+1]` and `sensor[00]` are
/// refused with the index as it must be written, and two spellings of one
/// value (`initial.dth_s`, `initial.dtheta_s`) are refused naming both.
#[test]
fn aliased_targets_are_refused_naming_both_spellings() {
    for (target, unit, canonical) in [
        ("params.assemblies[01].k_p", "unit = \"N m/rad\"\n", "`1`"),
        ("params.assemblies[+1].k_p", "unit = \"N m/rad\"\n", "`1`"),
        ("sensor[00].seed", "", "`0`"),
    ] {
        let distribution = if unit.is_empty() {
            "distribution = \"seed\"\n"
        } else {
            "distribution = \"lognormal\"\nsigma_log = 0.1\n"
        };
        let message = refusal(&format!(
            "[[dispersion]]\ntarget = \"{target}\"\n{unit}{distribution}"
        ));
        assert_names(&message, &[target, canonical]);
    }
    let twice = |a: &str, b: &str| {
        format!(
            "[[dispersion]]\ntarget = \"{a}\"\nunit = \"rad\"\ndistribution = \"normal\"\n\
             sigma = 1e-6\n[[dispersion]]\ntarget = \"{b}\"\nunit = \"rad\"\n\
             distribution = \"normal\"\nsigma = 2e-6\n"
        )
    };
    let message = refusal(&twice("initial.dth_s", "initial.dtheta_s"));
    assert_names(
        &message,
        &[
            "dispersion[1] (initial.dtheta_s)",
            "dispersion[0] (initial.dth_s)",
        ],
    );
    let message = refusal(&twice("initial.dth_s", "initial.dth_s"));
    assert_names(&message, &["dispersion[1]", "dispersion[0]"]);
}

/// Rule 4: the README's own example target, `params.assemblies[0].k_p`,
/// dispersed alone, is accepted (its nominal value goes into the design's
/// parameters, as for every dispersed parameter).
#[test]
fn an_assembly_member_dispersed_alone_is_accepted() {
    for target in ["params.assemblies[0].k_p", "params.assemblies[1].k_p"] {
        let campaign = load_with(
            &format!(
                "[[dispersion]]\ntarget = \"{target}\"\nunit = \"N m/rad\"\n\
                 distribution = \"lognormal\"\nsigma_log = 0.2\n"
            ),
            |t| t,
        )
        .unwrap_or_else(|e| panic!("{target}: {e}"));
        campaign.check_jobs(1).expect("run 0's loop is built");
    }
}

/// Rule 4: every entry of an inertia `list` is checked before any run (the
/// model's own rule: symmetric, positive definite), naming the entry.
#[test]
fn an_inertia_list_is_checked_entry_by_entry_before_any_run() {
    let list = |second: &str| {
        format!(
            "[[dispersion]]\ntarget = \"params.J_S\"\nunit = \"kg m^2\"\n\
             distribution = \"list\"\nvalues = [\n  [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]],\n  \
             {second},\n]\n"
        )
    };
    let message = refusal(&list("[[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]]"));
    assert_names(&message, &["params.J_S", "values[1]", "positive definite"]);
    let message = refusal(&list("[[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]"));
    assert_names(&message, &["params.J_S", "values[1]", "symmetric"]);
    let message = refusal(
        "[[dispersion]]\ntarget = \"params.m_S\"\nunit = \"kg\"\ndistribution = \"list\"\n\
         values = [1.0, -2.0]\n",
    );
    assert_names(&message, &["params.m_S", "values[1]"]);
    load_with(
        &list("[[3.0, 0.1, 0.0], [0.1, 2.0, 0.0], [0.0, 0.0, 1.0]]"),
        |t| t,
    )
    .expect("two positive-definite inertias");
}

/// Rule 4: a key of another distribution (`sigma` on a lognormal) would be
/// silently ignored: it is refused, naming the key and the distribution.
#[test]
fn a_key_of_another_distribution_is_refused() {
    for (distribution, key) in [
        (
            "distribution = \"lognormal\"\nsigma_log = 0.1\nsigma = 0.5\n",
            "`sigma`",
        ),
        (
            "distribution = \"normal\"\nsigma = 0.1\nmedian = 400.0\n",
            "`median`",
        ),
        (
            "distribution = \"uniform\"\nlow = 1.0\nhigh = 2.0\ntruncate = [0.0, 3.0]\n",
            "`truncate`",
        ),
        (
            "distribution = \"list\"\nvalues = [1.0]\nmean = 1.0\n",
            "`mean`",
        ),
    ] {
        let name = distribution
            .split('"')
            .nth(1)
            .expect("a distribution's name");
        let message = refusal(&format!(
            "[[dispersion]]\ntarget = \"params.m_S\"\nunit = \"kg\"\n{distribution}"
        ));
        assert_names(
            &message,
            &["params.m_S", key, &format!("a {name} dispersion")],
        );
    }
}

/// Rule 4, messages: a value from the campaign file is blamed on the
/// campaign file and its field, numbers are written short, and a value of
/// the wrong form names its field and the forms accepted.
#[test]
fn refusals_name_the_campaign_file_and_field_with_short_numbers() {
    let span = |value: &str| match load_with("", |t| {
        t.replace("span = 3600.0", &format!("span = {value}"))
    }) {
        Ok(_) => panic!("span = {value} accepted"),
        Err(m) => m,
    };
    for value in ["inf", "nan", "-inf"] {
        let message = span(value);
        assert_names(&message, &["campaign.toml", "span", "finite"]);
        assert!(!message.contains("null"), "{message}");
    }
    // A span too long for the limits: a short number, never 300 digits.
    assert_names(&span("1e300"), &["span"]);
    let message = refusal(
        "[[dispersion]]\ntarget = \"params.m_S\"\nunit = \"kg\"\ndistribution = \"normal\"\n\
         sigma = \"wide\"\n",
    );
    assert_names(
        &message,
        &[
            "campaign.toml",
            "dispersion[0].sigma",
            "a number, one number per entry",
        ],
    );
    let message = refusal(
        "[[dispersion]]\ntarget = \"params.m_S\"\nunit = \"kg\"\ndistribution = \"normal\"\n\
         sigma = 0.1\ntruncate = [1e300, 1e299]\n",
    );
    assert_names(&message, &["truncate", "1e300"]);
}
