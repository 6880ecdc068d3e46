//! `ksurv defend`: the reverse problem. Places at most `B` hazards at candidate sites so that
//! the team's best `Survive_k` (the attacker's `ksurv plan` on the defended problem) is as low
//! as possible; prints the defence, the attacker's plan, the undefended value and the baselines
//! (the library's `ksurv::defend`).

use super::common;
use super::output;
use super::pictures::PictureArgs;
use clap::{Args, ValueEnum};
use ksurv::defend::{self, DefendOptions, SearchMode};
use ksurv::maps::MapKind;
use ksurv::plan::heuristic::HeuristicOptions;
use ksurv::problem::read_json;
use ksurv::progress::Update;
use ksurv::Error;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const FLAGS: &str = "<flags>";

/// How the placement is searched.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq)]
pub enum SearchFlag {
    /// Greedy, swaps and the double oracle; exhaustive on tiny instances.
    Auto,
    /// Greedy with re-planning only.
    Greedy,
    /// Greedy, swaps and the double oracle, never exhaustive.
    DoubleOracle,
    /// Every placement against the complete search (refused past 10^6 placements).
    Exhaustive,
}

/// Arguments of `ksurv defend`.
#[derive(Args, Debug)]
pub struct DefendArgs {
    /// Problem file (JSON) with a "defence" block: {"budget": B, "sites": "all" | [V, ...],
    /// "hazard": {"p": P, "lethality": {...}}}.
    pub problem: PathBuf,
    /// Most hazards to place; overrides the defence block's budget.
    #[arg(long, allow_negative_numbers = true)]
    pub budget: Option<i64>,
    /// Overrides the problem's k.
    #[arg(long, short = 'k')]
    pub k: Option<usize>,
    /// The attacker's seed (`ksurv plan --seed`), also the random baseline's.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Anytime budget of the search in seconds: every phase stops at it with the best defence
    /// so far; time is kept back for the reported plans.
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// The attacker's own time limit (`ksurv plan --time-limit`) for the plans the output
    /// reports; the search's re-plans run without it.
    #[arg(long)]
    pub attacker_time_limit: Option<f64>,
    /// Node limit of the complete search that certifies the attacker's plans [default: 200000,
    /// and certification only on maps of at most 400 vertices or under --time-limit].
    #[arg(long)]
    pub node_limit: Option<u64>,
    /// Sites re-planned against per greedy step.
    #[arg(long, default_value_t = 4)]
    pub replan: usize,
    /// How the placement is searched.
    #[arg(long, value_enum, default_value = "auto")]
    pub search: SearchFlag,
    /// Write the output here instead of stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write the defended problem (without the defence block) here, for `ksurv plan`.
    #[arg(long)]
    pub out_problem: Option<PathBuf>,
    #[command(flatten)]
    pub pictures: PictureArgs,
    /// Report progress on stderr even when it is not a terminal (one line a second).
    #[arg(long)]
    pub progress: bool,
}

/// Runs `ksurv defend`.
pub fn run(a: DefendArgs) -> anyhow::Result<ExitCode> {
    let label = a.problem.display().to_string();
    let base = a
        .problem
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let mut value = read_json(&a.problem)?;
    let block = defend::take_defence(&mut value);
    let problem = common::problem_from_json(value.clone(), &base, &label, a.k)?;
    let mut block = block.ok_or_else(|| {
        Error::input(
            &label,
            "defence",
            "missing required field (ksurv defend needs a \"defence\" block)",
        )
    })?;
    if let Some(b) = a.budget {
        if b < 1 {
            return Err(Error::input(FLAGS, "--budget", format!("{b} must be at least 1")).into());
        }
        if let Some(o) = block.as_object_mut() {
            o.insert("budget".into(), b.into());
        }
    }
    let defence = defend::parse_defence(&block, &problem.map, &label)?;
    if a.pictures.geojson.is_some() && !matches!(problem.map.kind, MapKind::Geo(_)) {
        return Err(Error::input(
            FLAGS,
            "--geojson",
            "GeoJSON needs an OSM map (its paths in [lon, lat])",
        )
        .into());
    }
    let mut outputs = common::out_flag(&a.out);
    if let Some(p) = &a.out_problem {
        outputs.push(("--out-problem", p.as_path()));
    }
    outputs.extend(a.pictures.outputs());
    output::check(&outputs)?;
    if a.replan == 0 {
        return Err(Error::input(FLAGS, "--replan", "must be at least 1").into());
    }
    let opts = DefendOptions {
        attacker: HeuristicOptions {
            seed: a.seed,
            time_limit: a
                .attacker_time_limit
                .map(|t| ksurv::plan::time_limit(t, FLAGS, "--attacker-time-limit"))
                .transpose()?,
            ..Default::default()
        },
        time_limit: a
            .time_limit
            .map(|t| ksurv::plan::time_limit(t, FLAGS, "--time-limit"))
            .transpose()?,
        node_limit: a.node_limit,
        replan: a.replan,
        search: match a.search {
            SearchFlag::Auto => SearchMode::Auto,
            SearchFlag::Greedy => SearchMode::Greedy,
            SearchFlag::DoubleOracle => SearchMode::DoubleOracle,
            SearchFlag::Exhaustive => SearchMode::Exhaustive,
        },
        ..Default::default()
    };
    let reporter = super::progress::Reporter::with_words(a.progress, super::progress::DEFEND);
    let sink = |u: &Update| reporter.update(u);
    let out = defend::defend(&problem, &defence, &opts, &sink);
    reporter.finish();
    let out = out.map_err(|e| match e {
        Error::Limit(m) => Error::input(&label, "defence", m),
        e => e,
    })?;
    if let Some(p) = &a.out_problem {
        let mut json = defend::defended_json(&value, &problem, &out.sites, &defence.hazard);
        relocate(&mut json, &base, p);
        let mut text = serde_json::to_string_pretty(&json)?;
        text.push('\n');
        output::write(p, text.as_bytes())?;
    }
    common::write_output(common::opt_path(&a.out), &out.report.to_json())?;
    super::pictures::write_all(
        &a.pictures,
        &out.problem,
        Some(&out.paths),
        Some(&out.report.attacker),
    )?;
    Ok(ExitCode::SUCCESS)
}

/// Rewrites the relative file names of a problem's JSON (its map, a raster's image, a GeoJSON
/// layer) as absolute ones when the problem is written to another folder than `base`.
fn relocate(json: &mut Value, base: &Path, out: &Path) {
    let folder = |p: &Path| std::fs::canonicalize(p).ok();
    let out_dir = out.parent().filter(|p| !p.as_os_str().is_empty());
    if folder(base.join(".").as_path()) == folder(out_dir.unwrap_or(Path::new("."))) {
        return;
    }
    let fix = |v: &mut Value| {
        if let Some(s) = v.as_str() {
            let p = Path::new(s);
            if p.is_relative() {
                if let Ok(abs) = std::path::absolute(base.join(p)) {
                    *v = Value::String(abs.display().to_string());
                }
            }
        }
    };
    if let Some(map) = json.get_mut("map").and_then(Value::as_object_mut) {
        for key in ["movingai", "ros", "osm"] {
            if let Some(v) = map.get_mut(key) {
                fix(v);
            }
        }
    }
    if let Some(Value::Array(models)) = json.get_mut("traps") {
        for m in models {
            for key in ["image", "file"] {
                if let Some(v) = m.get_mut(key) {
                    fix(v);
                }
            }
        }
    }
}
