//! `ksurv plan`: the heuristic planner (paper Algorithm 1) or, with `--method exact`, the
//! complete search; from a problem file or from flags.

use super::common;
use super::trap_flags;
use anyhow::Context;
use clap::{Args, ValueEnum};
use ksurv::plan::generate::Generator;
use ksurv::plan::heuristic::{HeuristicOptions, DEFAULT_MAX_ROUTES};
use ksurv::plan::improve::{Mode, DEFAULT_WINDOW};
use ksurv::plan::names::DEFAULT_PENALTY_FACTOR;
use ksurv::plan::select::Selector;
use ksurv::plan::Planner;
use ksurv::problem::{read_json, Problem};
use ksurv::progress::Progress;
use ksurv::report::Report;
use ksurv::Error;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Planning methods.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq)]
pub enum PlanMethod {
    /// The heuristic pipeline.
    Heuristic,
    /// The complete search (proves optimality or certifies a gap).
    Exact,
}

/// The problem given by flags instead of a file, or flags overriding a problem file's values.
#[derive(Args, Debug, Default)]
pub struct ProblemFlags {
    /// Map file (MovingAI `.map`, ROS `.yaml`, OSM `.osm`/`.osm.gz`/`.osm.pbf`), instead of PROBLEM.
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// Start vertex: `x,y` (grid cell, ROS metres, OSM lon,lat) or a vertex id. With PROBLEM:
    /// replaces every robot's start.
    #[arg(long, allow_hyphen_values = true)]
    pub start: Option<String>,
    /// Goal vertex, as `--start`. With PROBLEM: replaces every robot's goal.
    #[arg(long, allow_hyphen_values = true)]
    pub goal: Option<String>,
    /// Number of robots, all with the same start and goal [default with --map: 5]. With
    /// PROBLEM: N robots with the file's start and goal, which must be one pair for all its
    /// robots unless --start and --goal are given.
    #[arg(long)]
    pub robots: Option<usize>,
    /// Disc trap radius in map units [default with --map: 5]. With PROBLEM: overrides
    /// `traps.radius` (`traps.mean_radius` of variable-disc); refused for explicit trap lists.
    #[arg(long)]
    pub radius: Option<f64>,
    /// Disc trap probability [default with --map: 0.004]. With PROBLEM: overrides `traps.p`;
    /// refused for explicit trap lists.
    #[arg(long)]
    pub p: Option<f64>,
    /// Lethality profile of the disc model's hazards instead of its radius (docs/FORMATS.md):
    /// `step:R[:PEAK]`, `linear:R[:PEAK]`, `exponential:S:R[:PEAK]`, `table:D,..:V,..[:PEAK]`,
    /// e.g. `linear:4`, `exponential:1.5:6`, `step:2:0.6`. With --risk: each cell's profile.
    /// Refused for other models.
    #[arg(long)]
    pub lethality: Option<String>,
    /// Risk raster (grey PNG or PGM, one pixel per cell of a grid or ROS map): a hazard at each
    /// cell of value v > 0, present with probability P_MAX · v / maxval, with the --lethality
    /// profile. Replaces the problem's traps.
    #[arg(long)]
    pub risk: Option<PathBuf>,
    /// Presence of a risk pixel at full value [default with --risk: 1]. Applies to --risk or a
    /// problem's `raster` model.
    #[arg(long)]
    pub p_max: Option<f64>,
    /// Grid neighbourhood, 4 or 8 [default: 4] (MovingAI, inline and ROS grids only). With
    /// PROBLEM: overrides `map.neighborhood`.
    #[arg(long)]
    pub neighborhood: Option<u8>,
    /// OSM densification spacing in metres (OSM maps only). With PROBLEM: overrides
    /// `map.spacing`.
    #[arg(long)]
    pub spacing: Option<f64>,
    /// OSM maps only: drop the road network's components of fewer OSM nodes than this, except
    /// the largest [default: 200; 0 or 1 keeps all]. With PROBLEM: overrides
    /// `map.min_component`.
    #[arg(long)]
    pub min_component: Option<usize>,
}

const FLAGS: &str = "<flags>";

impl ProblemFlags {
    /// Loads the problem: the file `problem` with these flags overriding its values, or the
    /// flags alone. The flags edit the problem's JSON, which the library then parses.
    pub fn load(&self, problem: Option<&Path>, k: Option<usize>) -> anyhow::Result<Problem> {
        self.validate()?;
        let (mut value, base, label) = match problem {
            Some(path) => {
                if self.map.is_some() {
                    return Err(Error::input(
                        FLAGS,
                        "--map",
                        "give a PROBLEM file or --map, not both",
                    )
                    .into());
                }
                let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
                (read_json(path)?, base, path.display().to_string())
            }
            None => {
                let cwd = std::env::current_dir().context("current directory")?;
                (self.skeleton()?, cwd, FLAGS.to_string())
            }
        };
        self.apply(&mut value, &label, problem.is_some())?;
        common::problem_from_json(value, &base, &label, k)
    }

    fn validate(&self) -> anyhow::Result<()> {
        for (name, v, ok, want) in [
            (
                "--radius",
                self.radius,
                self.radius.is_none_or(|r| r >= 0.0),
                "non-negative",
            ),
            (
                "--p",
                self.p,
                self.p.is_none_or(|p| (0.0..=1.0).contains(&p)),
                "in [0, 1]",
            ),
            (
                "--p-max",
                self.p_max,
                self.p_max.is_none_or(|p| (0.0..=1.0).contains(&p)),
                "in [0, 1]",
            ),
            (
                "--spacing",
                self.spacing,
                self.spacing.is_none_or(|s| s > 0.0),
                "positive",
            ),
        ] {
            if let Some(x) = v {
                if !x.is_finite() {
                    return Err(
                        Error::input(FLAGS, name, format!("{x} is not a finite number")).into(),
                    );
                }
                if !ok {
                    return Err(Error::input(FLAGS, name, format!("{x} must be {want}")).into());
                }
            }
        }
        if self.robots == Some(0) {
            return Err(Error::input(FLAGS, "--robots", "must be at least 1").into());
        }
        Ok(())
    }

    /// The problem of `--map` with the defaults; [`ProblemFlags::apply`] fills in the rest.
    fn skeleton(&self) -> anyhow::Result<Value> {
        let map = self
            .map
            .as_ref()
            .ok_or_else(|| Error::input(FLAGS, "--map", "give a PROBLEM file or --map"))?;
        for (flag, v) in [("--start", &self.start), ("--goal", &self.goal)] {
            if v.is_none() {
                return Err(Error::input(FLAGS, flag, "is required with --map").into());
            }
        }
        let name = map.to_string_lossy().to_lowercase();
        let key = if name.ends_with(".yaml") || name.ends_with(".yml") {
            "ros"
        } else if name.ends_with(".osm") || name.ends_with(".osm.gz") || name.ends_with(".pbf") {
            "osm"
        } else {
            "movingai"
        };
        Ok(json!({
            "map": {key: map.to_string_lossy()},
            "traps": {"model": "disc", "radius": 5.0, "p": 0.004},
            "robots": {"count": 5, "start": null, "goal": null},
            "k": 1,
        }))
    }

    /// Writes the flags into the problem JSON; a flag that cannot apply to it is an error.
    fn apply(&self, value: &mut Value, label: &str, problem_file: bool) -> anyhow::Result<()> {
        let Some(top) = value.as_object_mut() else {
            return Ok(()); // the parser reports it
        };
        let kind = top
            .get("map")
            .and_then(Value::as_object)
            .and_then(|m| {
                ["movingai", "grid", "ros", "osm", "graph"]
                    .into_iter()
                    .find(|k| m.contains_key(*k))
            })
            .unwrap_or("");
        let target = if problem_file {
            label
        } else {
            "the --map file"
        };
        let cannot = |flag: &str, why: String| -> anyhow::Error {
            Error::input(FLAGS, flag, format!("cannot apply to {target}: {why}")).into()
        };
        let kind_name = match kind {
            "movingai" => "a MovingAI grid",
            "grid" => "an inline grid",
            "ros" => "a ROS map",
            "osm" => "an OSM map",
            "graph" => "an explicit graph",
            _ => "no map",
        };
        const GRIDS: &[&str] = &["movingai", "grid", "ros"];
        let map_flags = [
            (
                "--neighborhood",
                "neighborhood",
                self.neighborhood.map(|n| json!(n)),
                GRIDS,
                "only grid maps (MovingAI, inline grid, ROS) take a neighborhood",
            ),
            (
                "--spacing",
                "spacing",
                self.spacing.map(|s| json!(s)),
                &["osm"],
                "only OSM maps take a spacing",
            ),
            (
                "--min-component",
                "min_component",
                self.min_component.map(|m| json!(m)),
                &["osm"],
                "only OSM maps take a minimum component size",
            ),
        ];
        for (flag, key, v, kinds, why) in map_flags {
            let Some(v) = v else { continue };
            if !kinds.contains(&kind) {
                return Err(cannot(flag, format!("{why}, and its map is {kind_name}")));
            }
            top["map"][key] = v;
        }
        if let Some(traps) = top.get_mut("traps") {
            let flags = trap_flags::TrapFlags {
                radius: self.radius,
                p: self.p,
                lethality: self.lethality.as_deref(),
                risk: self.risk.as_deref(),
                p_max: self.p_max,
            };
            trap_flags::apply(&flags, traps, &cannot)?;
        }
        let cells = matches!(kind, "movingai" | "grid");
        let start = self
            .start
            .as_deref()
            .map(|s| vertex(s, "--start", cells))
            .transpose()?;
        let goal = self
            .goal
            .as_deref()
            .map(|s| vertex(s, "--goal", cells))
            .transpose()?;
        let Some(robots) = top.get_mut("robots") else {
            return Ok(());
        };
        if let (Some(n), Value::Array(list)) = (self.robots, &*robots) {
            // One (start, goal) pair for all: the flags' or the file's robots'.
            let pair = |r: &Value, key: &str, flag: &Option<Value>| {
                flag.clone()
                    .unwrap_or_else(|| r.get(key).cloned().unwrap_or(Value::Null))
            };
            let pairs: Vec<(Value, Value)> = list
                .iter()
                .map(|r| (pair(r, "start", &start), pair(r, "goal", &goal)))
                .collect();
            let first = match (pairs.first(), &start, &goal) {
                (Some(p), _, _) => p.clone(),
                (None, Some(s), Some(g)) => (s.clone(), g.clone()),
                (None, _, _) => {
                    return Err(Error::input(label, "robots", format!("--robots {n} needs a start and goal: the file lists no robot (give --start and --goal)")).into())
                }
            };
            if let Some(i) = pairs.iter().position(|p| *p != first) {
                return Err(Error::input(
                    label,
                    "robots",
                    format!("--robots {n} needs every robot to share one start and goal, but robots[0] and robots[{i}] differ (give --start and --goal to replace them)"),
                )
                .into());
            }
            *robots = json!({"count": n, "start": first.0, "goal": first.1});
            return Ok(());
        }
        let set = |r: &mut Value| {
            if let Some(o) = r.as_object_mut() {
                for (key, v) in [("start", &start), ("goal", &goal)] {
                    if let Some(v) = v {
                        o.insert(key.into(), v.clone());
                    }
                }
            }
        };
        match robots {
            Value::Array(list) => list.iter_mut().for_each(set),
            r => {
                set(r);
                if let (Some(n), Some(o)) = (self.robots, r.as_object_mut()) {
                    o.insert("count".into(), json!(n));
                }
            }
        }
        Ok(())
    }
}

/// A `--start` / `--goal` value as problem JSON: a vertex id, or `x,y` (integers on cell grids).
fn vertex(s: &str, flag: &str, cells: bool) -> anyhow::Result<Value> {
    let bad = || Error::input(FLAGS, flag, format!("`{s}` is not `x,y` or a vertex id"));
    let nums: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad())?;
    Ok(match nums.as_slice() {
        [id] if id.fract() == 0.0 && *id >= 0.0 => json!(*id as u64),
        [x, y] if cells && x.fract() == 0.0 && y.fract() == 0.0 => json!([*x as i64, *y as i64]),
        [x, y] => json!([x, y]),
        _ => return Err(bad().into()),
    })
}

/// Arguments of `ksurv plan`.
#[derive(Args, Debug)]
pub struct PlanArgs {
    /// Problem file (JSON); or give the problem with --map, --start, --goal, ... The problem
    /// flags below override the file's values.
    pub problem: Option<PathBuf>,
    #[command(flatten)]
    pub flags: ProblemFlags,
    /// Overrides the problem's k [default with --map: 1].
    #[arg(long, short = 'k')]
    pub k: Option<usize>,
    /// Planning method.
    #[arg(long, value_enum, default_value = "heuristic")]
    pub method: PlanMethod,
    /// Candidate generator.
    #[arg(long, value_enum, default_value = "penalty")]
    pub generate: Generator,
    /// Edge-length multiplier of the penalty generator [default: 2]; with --generate penalty
    /// only.
    #[arg(long)]
    pub penalty_factor: Option<f64>,
    /// Initial selection.
    #[arg(long, value_enum, default_value = "first-n")]
    pub select: Selector,
    /// Number of candidate paths w.
    #[arg(long, default_value_t = 100)]
    pub candidates: usize,
    /// Number of local maxima T.
    #[arg(long, default_value_t = 3)]
    pub local_maxima: usize,
    /// Local search.
    #[arg(long, value_enum, default_value = "joint")]
    pub improve: Mode,
    /// Longest subpath (in vertices) that shortening replaces in one move.
    #[arg(long, default_value_t = DEFAULT_WINDOW)]
    pub window: usize,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write the plan here instead of stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub pictures: super::pictures::PictureArgs,
    /// Stop after this many seconds and return the best plan so far (exact method: with a
    /// certified gap).
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Exact method: stop after this many search nodes.
    #[arg(long)]
    pub node_limit: Option<u64>,
    /// Most distinct routes the plan uses (1..=24). Up to this many robots every robot has its
    /// own slot; past it robots share routes, and local search moves robots between routes.
    #[arg(long, default_value_t = DEFAULT_MAX_ROUTES)]
    pub max_routes: usize,
    /// Report progress on stderr even when it is not a terminal (one line a second). On a
    /// terminal a spinner is drawn for any plan that runs over a second.
    #[arg(long)]
    pub progress: bool,
}

/// Heuristic options from the flags, validated.
pub fn heuristic_options(a: &PlanArgs) -> anyhow::Result<HeuristicOptions> {
    let flags = "<flags>";
    let penalty_factor = match (a.generate, a.penalty_factor) {
        (Generator::Penalty { .. }, f) => f.unwrap_or(DEFAULT_PENALTY_FACTOR),
        (g, Some(_)) => {
            return Err(Error::input(
                flags,
                "--penalty-factor",
                format!("applies to --generate penalty only, not {}", g.name()),
            )
            .into())
        }
        (_, None) => DEFAULT_PENALTY_FACTOR,
    };
    if !(penalty_factor.is_finite() && penalty_factor > 1.0) {
        return Err(Error::input(
            flags,
            "--penalty-factor",
            format!("{penalty_factor} must be a number greater than 1"),
        )
        .into());
    }
    if a.node_limit.is_some() && !matches!(a.method, PlanMethod::Exact) {
        return Err(Error::input(flags, "--node-limit", "applies to --method exact only").into());
    }
    if a.candidates == 0 {
        return Err(Error::input(flags, "--candidates", "must be at least 1").into());
    }
    let max = ksurv::eval::MAX_EXACT_PATHS;
    if a.max_routes == 0 || a.max_routes > max {
        return Err(Error::input(
            flags,
            "--max-routes",
            format!("{} is outside 1..={max}", a.max_routes),
        )
        .into());
    }
    if a.local_maxima == 0 {
        return Err(Error::input(flags, "--local-maxima", "must be at least 1").into());
    }
    Ok(HeuristicOptions {
        generate: match a.generate {
            Generator::Penalty { .. } => Generator::Penalty {
                factor: penalty_factor,
            },
            g => g,
        },
        select: a.select,
        candidates: a.candidates,
        local_maxima: a.local_maxima,
        improve: a.improve,
        seed: a.seed,
        window: a.window,
        max_routes: a.max_routes,
        time_limit: common::time_limit(a.time_limit)?,
    })
}

/// Plans and returns the report (used by `plan` and `demo`).
pub fn plan_report(
    problem: &Problem,
    k: usize,
    opts: &HeuristicOptions,
    progress: &dyn Progress,
) -> anyhow::Result<Report> {
    Ok(ksurv::plan::plan_report(problem, k, Planner::Heuristic, opts, progress)?.report)
}

/// Runs `ksurv plan`.
pub fn run(a: PlanArgs) -> anyhow::Result<ExitCode> {
    let started = std::time::Instant::now();
    let problem = a.flags.load(a.problem.as_deref(), a.k)?;
    super::output::check(&[common::out_flag(&a.out), a.pictures.outputs()].concat())?;
    let opts = heuristic_options(&a)?;
    let load_ms = super::eval::ms_since(started);
    let reporter = super::progress::Reporter::new(a.progress);
    let sink = |u: &ksurv::progress::Update| reporter.update(u);
    let planner = match a.method {
        PlanMethod::Heuristic => Planner::Heuristic,
        PlanMethod::Exact => Planner::Exact {
            node_limit: a.node_limit,
        },
    };
    let report =
        ksurv::plan::plan_report(&problem, problem.k, planner, &opts, &sink).map(|p| p.report);
    reporter.finish();
    let mut report = report?;
    // Loading (reading the problem, binding its map and traps) comes before any time limit.
    if let Some(phases) = &mut report.phases {
        phases.insert(
            0,
            ksurv::report::Phase {
                name: "load".into(),
                ms: load_ms,
                survivability: None,
            },
        );
    }
    common::write_json(common::opt_path(&a.out), &report)?;
    let paths: Vec<Vec<u32>> = report.paths.iter().map(|p| p.vertices.clone()).collect();
    super::pictures::write_all(&a.pictures, &problem, Some(&paths), Some(&report))?;
    Ok(ExitCode::SUCCESS)
}
