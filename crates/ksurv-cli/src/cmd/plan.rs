//! `ksurv plan`: the heuristic planner (paper Algorithm 1) or, with `--method exact`, the
//! complete search; from a problem file or from flags.

use super::common;
use anyhow::Context;
use clap::{Args, ValueEnum};
use ksurv::plan::generate::Generator;
use ksurv::plan::heuristic::{plan, HeuristicOptions, DEFAULT_MAX_ROUTES};
use ksurv::plan::improve::{Mode, DEFAULT_WINDOW};
use ksurv::plan::select::Selector;
use ksurv::problem::Problem;
use ksurv::report::Report;
use ksurv::Error;
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

/// Candidate generators.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq)]
pub enum GenArg {
    /// Uniform random spanning trees (Wilson).
    RandomTree,
    /// Iterative penalty method.
    Penalty,
    /// Yen's k shortest loopless paths.
    KShortest,
}

/// Selection methods.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq)]
pub enum SelectArg {
    /// Uniformly at random.
    Random,
    /// The first n generated.
    FirstN,
    /// Max sum of pairwise Fréchet distances.
    RemoteClique,
    /// Max min pairwise Fréchet distance.
    RemoteEdge,
    /// Max sum of nearest-neighbour Fréchet distances.
    RemotePseudoforest,
    /// Erickson & LaValle survivability.
    Survivability,
}

/// Local search procedures.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq)]
pub enum ImproveArg {
    /// ksurv's joint moves of coinciding paths (default).
    Joint,
    /// The paper's one-path-at-a-time procedure.
    Paper,
}

/// Planning methods.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq)]
pub enum PlanMethod {
    /// The heuristic pipeline.
    Heuristic,
    /// The complete search (proves optimality or certifies a gap).
    Exact,
}

/// The problem given by flags instead of a file.
#[derive(Args, Debug, Default)]
pub struct ProblemFlags {
    /// Map file (MovingAI `.map`, ROS `.yaml`, OSM `.osm`/`.osm.gz`/`.osm.pbf`), instead of PROBLEM.
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// Start vertex: `x,y` (grid cell, ROS metres, OSM lon,lat) or a vertex id.
    #[arg(long, allow_hyphen_values = true)]
    pub start: Option<String>,
    /// Goal vertex, as `--start`.
    #[arg(long, allow_hyphen_values = true)]
    pub goal: Option<String>,
    /// Number of robots (all with the same start and goal).
    #[arg(long, default_value_t = 5)]
    pub robots: usize,
    /// Disc trap radius (map units).
    #[arg(long)]
    pub radius: Option<f64>,
    /// Disc trap probability.
    #[arg(long)]
    pub p: Option<f64>,
    /// Grid neighbourhood, 4 or 8.
    #[arg(long)]
    pub neighborhood: Option<u8>,
    /// OSM densification spacing in metres.
    #[arg(long)]
    pub spacing: Option<f64>,
}

impl ProblemFlags {
    /// Builds the problem JSON from flags and loads it with the file parser.
    pub fn load(&self, k: Option<usize>) -> anyhow::Result<Problem> {
        let flags = "<flags>";
        for (name, v) in [
            ("--radius", self.radius),
            ("--p", self.p),
            ("--spacing", self.spacing),
        ] {
            if let Some(x) = v {
                if !x.is_finite() {
                    return Err(
                        Error::input(flags, name, format!("{x} is not a finite number")).into(),
                    );
                }
            }
        }
        let map = self
            .map
            .as_ref()
            .ok_or_else(|| Error::input(flags, "--map", "give a PROBLEM file or --map"))?;
        let name = map.to_string_lossy().to_lowercase();
        let mut m = serde_json::Map::new();
        let key = if name.ends_with(".yaml") || name.ends_with(".yml") {
            "ros"
        } else if name.ends_with(".osm") || name.ends_with(".osm.gz") || name.ends_with(".pbf") {
            "osm"
        } else {
            "movingai"
        };
        m.insert(key.into(), json!(map.to_string_lossy()));
        if let Some(nb) = self.neighborhood {
            m.insert("neighborhood".into(), json!(nb));
        }
        if let Some(s) = self.spacing {
            m.insert("spacing".into(), json!(s));
        }
        let vertex = |s: &Option<String>, flag: &str| -> anyhow::Result<serde_json::Value> {
            let s = s
                .as_ref()
                .ok_or_else(|| Error::input(flags, flag, "is required with --map"))?;
            let parts: Vec<&str> = s.split(',').map(str::trim).collect();
            let nums: Vec<f64> = parts
                .iter()
                .map(|p| p.parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| {
                    Error::input(flags, flag, format!("`{s}` is not `x,y` or a vertex id"))
                })?;
            Ok(match nums.as_slice() {
                [id] if id.fract() == 0.0 && *id >= 0.0 => json!(*id as u64),
                [x, y] if x.fract() == 0.0 && y.fract() == 0.0 && key == "movingai" => {
                    json!([*x as i64, *y as i64])
                }
                [x, y] => json!([x, y]),
                _ => {
                    return Err(Error::input(
                        flags,
                        flag,
                        format!("`{s}` is not `x,y` or a vertex id"),
                    )
                    .into())
                }
            })
        };
        let problem = json!({
            "map": m,
            "traps": {"model": "disc", "radius": self.radius.unwrap_or(5.0), "p": self.p.unwrap_or(0.004)},
            "robots": {"count": self.robots, "start": vertex(&self.start, "--start")?, "goal": vertex(&self.goal, "--goal")?},
            "k": k.unwrap_or(1),
        });
        let cwd = std::env::current_dir().context("current directory")?;
        Ok(Problem::from_json(&problem, &cwd, flags)?)
    }
}

/// Arguments of `ksurv plan`.
#[derive(Args, Debug)]
pub struct PlanArgs {
    /// Problem file (JSON); or give the problem with --map, --start, --goal, ...
    pub problem: Option<PathBuf>,
    #[command(flatten)]
    pub flags: ProblemFlags,
    /// Overrides the problem's k.
    #[arg(long, short = 'k')]
    pub k: Option<usize>,
    /// Planning method.
    #[arg(long, value_enum, default_value = "heuristic")]
    pub method: PlanMethod,
    /// Candidate generator.
    #[arg(long, value_enum, default_value = "penalty")]
    pub generate: GenArg,
    /// Edge-length multiplier of the penalty generator.
    #[arg(long, default_value_t = 2.0)]
    pub penalty_factor: f64,
    /// Initial selection.
    #[arg(long, value_enum, default_value = "first-n")]
    pub select: SelectArg,
    /// Number of candidate paths w.
    #[arg(long, default_value_t = 100)]
    pub candidates: usize,
    /// Number of local maxima T.
    #[arg(long, default_value_t = 3)]
    pub local_maxima: usize,
    /// Local search.
    #[arg(long, value_enum, default_value = "joint")]
    pub improve: ImproveArg,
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
}

/// Heuristic options from the flags, validated.
pub fn heuristic_options(a: &PlanArgs) -> anyhow::Result<HeuristicOptions> {
    let flags = "<flags>";
    if !(a.penalty_factor.is_finite() && a.penalty_factor > 1.0) {
        return Err(Error::input(
            flags,
            "--penalty-factor",
            format!("{} must be a number greater than 1", a.penalty_factor),
        )
        .into());
    }
    if a.candidates == 0 {
        return Err(Error::input(flags, "--candidates", "must be at least 1").into());
    }
    if a.local_maxima == 0 {
        return Err(Error::input(flags, "--local-maxima", "must be at least 1").into());
    }
    Ok(HeuristicOptions {
        generate: match a.generate {
            GenArg::RandomTree => Generator::RandomTree,
            GenArg::Penalty => Generator::Penalty {
                factor: a.penalty_factor,
            },
            GenArg::KShortest => Generator::KShortest,
        },
        select: match a.select {
            SelectArg::Random => Selector::Random,
            SelectArg::FirstN => Selector::FirstN,
            SelectArg::RemoteClique => Selector::RemoteClique,
            SelectArg::RemoteEdge => Selector::RemoteEdge,
            SelectArg::RemotePseudoforest => Selector::RemotePseudoforest,
            SelectArg::Survivability => Selector::Survivability,
        },
        candidates: a.candidates,
        local_maxima: a.local_maxima,
        improve: match a.improve {
            ImproveArg::Joint => Mode::Joint,
            ImproveArg::Paper => Mode::Paper,
        },
        seed: a.seed,
        window: a.window,
        max_routes: a.max_routes,
        time_limit: match a.time_limit {
            Some(t) if !(t.is_finite() && t > 0.0) => {
                return Err(Error::input(
                    flags,
                    "--time-limit",
                    format!("{t} must be a positive number of seconds"),
                )
                .into())
            }
            Some(t) => Some(std::time::Duration::from_secs_f64(t)),
            None => None,
        },
    })
}

/// The `method` block of the output.
pub fn method_json(o: &HeuristicOptions) -> serde_json::Value {
    let mut m = json!({
        "name": "heuristic",
        "generate": o.generate.name(),
        "select": o.select.name(),
        "candidates": o.candidates,
        "local_maxima": o.local_maxima,
        "improve": match o.improve { Mode::Joint => "joint", Mode::Paper => "paper" },
        "seed": o.seed,
        "max_routes": o.max_routes,
    });
    if let Generator::Penalty { factor } = o.generate {
        m["penalty_factor"] = json!(factor);
    }
    m
}

/// Plans and returns the report (used by `plan` and `demo`).
pub fn plan_report(problem: &Problem, k: usize, opts: &HeuristicOptions) -> anyhow::Result<Report> {
    let out = plan(problem, k, opts)?;
    let mut report = Report::new(problem, k, &out.paths, &out.evaluation);
    let mut method = method_json(opts);
    if let Some(t) = opts.time_limit {
        method["time_limit"] = json!(t.as_secs_f64());
        method["stopped_early"] = json!(out.stopped_early);
    }
    report.method = Some(method);
    report.phases = Some(out.phases);
    Ok(report)
}

/// Runs `ksurv plan`.
pub fn run(a: PlanArgs) -> anyhow::Result<ExitCode> {
    let problem = match &a.problem {
        Some(p) => common::load_problem(p, a.k)?,
        None => a.flags.load(a.k)?,
    };
    let opts = heuristic_options(&a)?;
    let report = match a.method {
        PlanMethod::Heuristic => plan_report(&problem, problem.k, &opts)?,
        PlanMethod::Exact => exact_report(&problem, &opts, &a)?,
    };
    common::write_output(common::opt_path(&a.out), &report.to_json())?;
    let paths: Vec<Vec<u32>> = report.paths.iter().map(|p| p.vertices.clone()).collect();
    super::pictures::write_all(&a.pictures, &problem, Some(&paths), Some(&report))?;
    Ok(ExitCode::SUCCESS)
}

/// The complete search, seeded with the heuristic plan.
fn exact_report(
    problem: &Problem,
    opts: &HeuristicOptions,
    a: &PlanArgs,
) -> anyhow::Result<Report> {
    use ksurv::plan::exact::{solve, ExactOptions};
    let time_limit = match a.time_limit {
        Some(t) if !(t.is_finite() && t > 0.0) => {
            return Err(Error::input(
                "<flags>",
                "--time-limit",
                format!("{t} must be a positive number of seconds"),
            )
            .into())
        }
        Some(t) => Some(std::time::Duration::from_secs_f64(t)),
        None => None,
    };
    let k = problem.k;
    let start = std::time::Instant::now();
    // The time limit is the search's; the incumbent is bounded by its own w and T.
    let heuristic = plan(
        problem,
        k,
        &HeuristicOptions {
            time_limit: None,
            ..*opts
        },
    )?;
    let heuristic_ms = start.elapsed().as_secs_f64() * 1e3;
    let progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let eo = ExactOptions {
        time_limit,
        node_limit: a.node_limit,
        progress,
    };
    let out = solve(problem, k, &eo, Some(&heuristic.paths))?;
    let ev = ksurv::eval::evaluate(
        &problem.traps,
        &problem.map.graph,
        &out.paths,
        k,
        ksurv::eval::Method::Exact,
    )?;
    let mut report = Report::new(problem, k, &out.paths, &ev);
    report.method = Some(json!({
        "name": "exact",
        "incumbent": method_json(opts),
        "time_limit": a.time_limit,
        "node_limit": a.node_limit,
        "nodes": out.nodes,
    }));
    report.phases = Some(vec![
        ksurv::report::Phase {
            name: "heuristic".into(),
            ms: (heuristic_ms * 1e3).round() / 1e3,
            survivability: Some(heuristic.evaluation.survive_k(k)),
        },
        ksurv::report::Phase {
            name: "search".into(),
            ms: (out.elapsed.as_secs_f64() * 1e6).round() / 1e3,
            survivability: Some(out.survivability),
        },
    ]);
    report.optimal = out.optimal;
    report.upper_bound = Some(if out.optimal {
        report.survivability
    } else {
        out.upper_bound.max(report.survivability)
    });
    Ok(report)
}
