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
    /// certification runs on maps of at most 400 vertices, or when --node-limit or --time-limit
    /// is given].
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
    common::write_json(common::opt_path(&a.out), &out.report)?;
    if a.pictures.svg.is_some() || a.pictures.png.is_some() {
        let svg = picture(&problem, &out, &defence.hazard, a.pictures.traps_seed);
        if let Some(p) = &a.pictures.svg {
            output::write(p, svg.as_bytes())?;
        }
        if let Some(p) = &a.pictures.png {
            let png = ksurv_render::svg_to_png(&svg)
                .map_err(|e| anyhow::anyhow!("rendering PNG: {e}"))?;
            output::write(p, &png)?;
        }
    }
    let geo = PictureArgs {
        svg: None,
        png: None,
        ..a.pictures.clone()
    };
    super::pictures::write_all(
        &geo,
        &out.problem,
        Some(&out.paths),
        Some(&out.report.attacker),
    )?;
    Ok(ExitCode::SUCCESS)
}

/// The defence's picture: the undefended plan on the left; on the right the attacker's answer
/// on the defended problem, each chosen site marked with its hazard's reach (a dashed red
/// circle) and presence. The traps drawn are one realisation (`--traps-seed`) of each side's
/// problem.
fn picture(
    problem: &ksurv::Problem,
    out: &defend::Defended,
    hazard: &defend::DefenceHazard,
    seed: u64,
) -> String {
    let r = &out.report;
    let left = ksurv_render::render_svg(
        problem,
        Some(&out.undefended),
        &ksurv_render::RenderOptions {
            traps_seed: Some(seed),
            title: Some("undefended".into()),
            survivability: Some(r.undefended_survivability),
            k: Some(problem.k),
            ..Default::default()
        },
    );
    let title = format!(
        "{} hazard{} of p = {}",
        out.sites.len(),
        if out.sites.len() == 1 { "" } else { "s" },
        hazard.p
    );
    let right = ksurv_render::render_svg(
        &out.problem,
        Some(&out.paths),
        &ksurv_render::RenderOptions {
            traps_seed: Some(seed),
            title: Some(title),
            survivability: Some(r.attacker_survivability),
            k: Some(problem.k),
            ..Default::default()
        },
    );
    let right = match site_marks(&out.problem, &right, &out.sites, hazard) {
        Some(marks) => {
            let at = right.rfind("</svg>").unwrap_or(right.len());
            format!("{}{marks}{}", &right[..at], &right[at..])
        }
        None => right,
    };
    // The right panel's ids are renamed so that they cannot resolve to the left panel's.
    let right = right
        .replace("id=\"", "id=\"d-")
        .replace("url(#", "url(#d-")
        .replace("href=\"#", "href=\"#d-");
    let (w1, h1) = size(&left);
    let (w2, h2) = size(&right);
    let nest = |svg: &str, x: f64| svg.replacen("<svg ", &format!("<svg x=\"{x}\" y=\"0\" "), 1);
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n<rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n{}{}</svg>\n",
        nest(&left, 0.0),
        nest(&right, w1),
        w = w1 + w2,
        h = h1.max(h2),
    )
}

/// The `width` and `height` of an SVG's root element.
fn size(svg: &str) -> (f64, f64) {
    let head = &svg[..svg.find('>').unwrap_or(svg.len())];
    let attr = |name: &str| {
        let key = format!(" {name}=\"");
        head.find(&key)
            .and_then(|i| head[i + key.len()..].split('"').next())
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    (attr("width"), attr("height"))
}

/// The chosen sites drawn over a panel: a dashed red circle of the hazard's reach and a dot at
/// each site, placed by the map's frame in the panel (`<rect id="map">`) and the bounds the
/// renderer gives it (ksurv-render's `bounds`, repeated here as it is not public: cell grids
/// row-down, cropped to their free cells where these fill under 60% of the grid; explicit
/// graphs and OSM maps y-up, their vertices' box padded by 4%). `None` on world-metre grids
/// and where the panel has no map frame.
fn site_marks(
    problem: &ksurv::Problem,
    svg: &str,
    sites: &[u32],
    hazard: &defend::DefenceHazard,
) -> Option<String> {
    let i = svg.find("<rect id=\"map\"")?;
    let tag = &svg[i..i + svg[i..].find('>')?];
    let attr = |name: &str| -> Option<f64> {
        let key = format!(" {name}=\"");
        tag.find(&key)
            .and_then(|j| tag[j + key.len()..].split('"').next())?
            .parse()
            .ok()
    };
    let (x, y, w) = (attr("x")?, attr("y")?, attr("width")?);
    let g = &problem.map.graph;
    let (min, max, flip) = match problem.map.grid() {
        Some(grid) if grid.frame == ksurv::maps::grid::GridFrame::Cells => {
            // Cropped to the free cells (and 3 more) where they fill little of the grid.
            let (mut x0, mut y0, mut x1, mut y1) = (0, 0, grid.width - 1, grid.height - 1);
            let (mut lx, mut ly, mut hx, mut hy) = (usize::MAX, usize::MAX, 0, 0);
            for &c in &grid.cell_of_vertex {
                let (cx, cy) = (c as usize % grid.width, c as usize / grid.width);
                (lx, ly, hx, hy) = (lx.min(cx), ly.min(cy), hx.max(cx), hy.max(cy));
            }
            if !grid.cell_of_vertex.is_empty()
                && (((hx - lx + 1) * (hy - ly + 1)) as f64)
                    < 0.6 * (grid.width * grid.height) as f64
            {
                (x0, y0) = (lx.saturating_sub(3), ly.saturating_sub(3));
                (x1, y1) = ((hx + 3).min(grid.width - 1), (hy + 3).min(grid.height - 1));
            }
            let (a, b, c) = (
                grid.cell_coord(x0, y0),
                grid.cell_coord(x1, y1),
                grid.cell_size() / 2.0,
            );
            (
                [a[0].min(b[0]) - c, a[1].min(b[1]) - c],
                [a[0].max(b[0]) + c, a[1].max(b[1]) + c],
                false,
            )
        }
        Some(_) => return None,
        None => {
            let mut min = [f64::INFINITY; 2];
            let mut max = [f64::NEG_INFINITY; 2];
            for c in g.coords() {
                for a in 0..2 {
                    min[a] = min[a].min(c[a]);
                    max[a] = max[a].max(c[a]);
                }
            }
            let span = (max[0] - min[0]).max(max[1] - min[1]);
            let pad = if span > 0.0 { 0.04 * span } else { 1.0 };
            (
                [min[0] - pad, min[1] - pad],
                [max[0] + pad, max[1] + pad],
                true,
            )
        }
    };
    let scale = w / (max[0] - min[0]);
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    let reach = hazard.lethality.reach() * scale;
    let mut out = String::from("<g id=\"defence-sites\" clip-path=\"url(#mapclip)\">\n");
    for &v in sites {
        let c = g.coord(v);
        let px = x + (c[0] - min[0]) * scale;
        let py = if flip {
            y + (max[1] - c[1]) * scale
        } else {
            y + (c[1] - min[1]) * scale
        };
        out += &format!(
            "<circle class=\"site-reach\" cx=\"{px:.2}\" cy=\"{py:.2}\" r=\"{reach:.2}\" fill=\"#d62728\" fill-opacity=\"{:.2}\" stroke=\"#d62728\" stroke-width=\"1.5\" stroke-dasharray=\"4 3\"/>\n<circle class=\"site\" cx=\"{px:.2}\" cy=\"{py:.2}\" r=\"3.5\" fill=\"#d62728\" stroke=\"white\" stroke-width=\"1\"/>\n",
            0.08 + 0.2 * hazard.p
        );
    }
    out += "</g>\n";
    Some(out)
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
