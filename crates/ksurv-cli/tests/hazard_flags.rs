//! The hazard flags (`--lethality`, `--risk`, `--p-max`): each gives the same plan as the
//! problem file that says the same thing, or is refused with one `error:` line and exit 2.

mod support;
use serde_json::{json, Value};
use support::*;

/// The plan without its timings.
fn plan_of(args: &[&str]) -> Value {
    let mut v = ok(args);
    for p in v["phases"].as_array_mut().unwrap() {
        p.as_object_mut().unwrap().remove("ms");
    }
    v
}

fn grid(dir: &std::path::Path, name: &str, traps: Value) -> String {
    let rows = vec!["........"; 6];
    write(
        dir,
        name,
        json!({"map": {"grid": rows}, "traps": traps,
               "robots": {"count": 3, "start": [0, 0], "goal": [7, 5]}, "k": 2})
        .to_string(),
    )
}

#[test]
fn flags_equal_the_problem_file() {
    let dir = temp_dir("hazard-flags");
    let disc = grid(
        &dir,
        "disc.json",
        json!({"model": "disc", "radius": 1, "p": 0.05}),
    );
    let field = grid(
        &dir,
        "field.json",
        json!({"model": "disc", "p": 0.05,
               "lethality": {"profile": "exponential", "scale": 1.5, "radius": 3, "peak": 0.7}}),
    );
    assert_eq!(
        plan_of(&["plan", &disc, "--lethality", "exponential:1.5:3:0.7"]),
        plan_of(&["plan", &field])
    );
    // A risk image: 8 × 6 pixels, one per cell.
    let pixels: Vec<String> = (0..48).map(|i| ((i * 37) % 11 * 20).to_string()).collect();
    let image = write(
        &dir,
        "risk.pgm",
        format!("P2 8 6 200\n{}\n", pixels.join(" ")),
    );
    let raster = grid(
        &dir,
        "raster.json",
        json!({"model": "raster", "image": "risk.pgm", "p_max": 0.4,
               "lethality": {"profile": "linear", "radius": 2}}),
    );
    assert_eq!(
        plan_of(&[
            "plan",
            &disc,
            "--risk",
            &image,
            "--p-max",
            "0.4",
            "--lethality",
            "linear:2"
        ]),
        plan_of(&["plan", &raster])
    );
    assert_eq!(
        plan_of(&["plan", &raster, "--p-max", "0.4"]),
        plan_of(&["plan", &raster])
    );
}

#[test]
fn flags_that_cannot_apply_are_refused() {
    let dir = temp_dir("hazard-flags-bad");
    let disc = grid(
        &dir,
        "disc.json",
        json!({"model": "disc", "radius": 1, "p": 0.05}),
    );
    let fixed = grid(
        &dir,
        "fixed.json",
        json!({"model": "fixed", "traps": [{"vertices": [[1, 1]], "p": 0.5}]}),
    );
    let image = write(
        &dir,
        "risk.pgm",
        "P2 8 6 1\n".to_string() + &"0 1 ".repeat(24),
    );
    for (args, needles) in [
        (
            vec!["plan", &fixed, "--lethality", "linear:2"],
            vec!["--lethality", "`fixed`"],
        ),
        (
            vec!["plan", &disc, "--p-max", "0.5"],
            vec!["--p-max", "`disc`"],
        ),
        (
            vec!["plan", &disc, "--lethality", "linear:2", "--radius", "2"],
            vec!["--lethality", "not both"],
        ),
        (
            vec!["plan", &disc, "--lethality", "cone:2"],
            vec!["--lethality", "unknown profile"],
        ),
        (
            vec!["plan", &disc, "--lethality", "linear:0"],
            vec!["traps.lethality.radius"],
        ),
        (
            vec!["plan", &disc, "--lethality", "exponential:1"],
            vec!["--lethality", "expected"],
        ),
        (
            vec!["plan", &disc, "--risk", &image],
            vec!["--risk", "needs --lethality"],
        ),
        (
            vec![
                "plan",
                &disc,
                "--risk",
                &image,
                "--lethality",
                "step:1",
                "--p",
                "0.1",
            ],
            vec!["--p", "--risk replaces"],
        ),
        (
            vec![
                "plan",
                &disc,
                "--risk",
                "missing.pgm",
                "--lethality",
                "step:1",
            ],
            vec!["--risk", "missing.pgm"],
        ),
        (
            vec![
                "plan",
                &disc,
                "--risk",
                &image,
                "--lethality",
                "step:1",
                "--p-max",
                "1.5",
            ],
            vec!["--p-max", "in [0, 1]"],
        ),
    ] {
        refused(&args, &needles);
    }
}
