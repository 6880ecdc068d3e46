//! A request's `options`, read as `ksurv plan` and `ksurv eval` read their flags (the same
//! names with underscores, the same defaults and checks), so that the API's answers equal the
//! command line's.

use crate::error::ApiError;
use ksurv::plan::generate::Generator;
use ksurv::plan::heuristic::{HeuristicOptions, DEFAULT_MAX_ROUTES};
use ksurv::plan::improve::{Mode, DEFAULT_WINDOW};
use ksurv::plan::names::DEFAULT_PENALTY_FACTOR;
use ksurv::plan::select::Selector;
use ksurv::plan::Planner;
use serde_json::{Map, Value};
use std::str::FromStr;
use std::time::Duration;

const PART: &str = "options";

/// The options object of a request (`{}` when absent); anything else is refused.
pub fn object(v: Option<&Value>) -> Result<Map<String, Value>, ApiError> {
    match v {
        None | Some(Value::Null) => Ok(Map::new()),
        Some(Value::Object(o)) => Ok(o.clone()),
        Some(_) => Err(ApiError::field("request", "options", "must be an object")),
    }
}

/// Reads the fields of an options object, refusing those it does not know.
struct Fields<'a> {
    o: &'a Map<String, Value>,
}

impl<'a> Fields<'a> {
    fn new(o: &'a Map<String, Value>, known: &[&str], hint: &str) -> Result<Self, ApiError> {
        if let Some(k) = o.keys().find(|k| !known.contains(&k.as_str())) {
            return Err(ApiError::field(
                PART,
                k,
                format!("unknown option{hint} (known: {})", known.join(", ")),
            ));
        }
        Ok(Fields { o })
    }

    fn uint(&self, key: &str) -> Result<Option<u64>, ApiError> {
        match self.o.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(v) => v.as_u64().map(Some).ok_or_else(|| {
                ApiError::field(PART, key, format!("{v} is not a non-negative integer"))
            }),
        }
    }

    fn usize(&self, key: &str) -> Result<Option<usize>, ApiError> {
        self.uint(key)?
            .map(|v| {
                usize::try_from(v)
                    .map_err(|_| ApiError::field(PART, key, format!("{v} is too large")))
            })
            .transpose()
    }

    fn number(&self, key: &str) -> Result<Option<f64>, ApiError> {
        match self.o.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(v) => v
                .as_f64()
                .map(Some)
                .ok_or_else(|| ApiError::field(PART, key, format!("{v} is not a number"))),
        }
    }

    fn name<T: FromStr>(&self, key: &str) -> Result<Option<T>, ApiError>
    where
        T::Err: std::fmt::Display,
    {
        match self.o.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(Value::String(s)) => T::from_str(s)
                .map(Some)
                .map_err(|e| ApiError::field(PART, key, e)),
            Some(v) => Err(ApiError::field(PART, key, format!("{v} is not a string"))),
        }
    }

    fn time_limit(&self) -> Result<Option<Duration>, ApiError> {
        self.number("time_limit")?
            .map(|t| ksurv::plan::time_limit(t, PART, "time_limit").map_err(ApiError::library))
            .transpose()
    }
}

/// The options of `POST /api/plan`: `ksurv plan`'s flags.
pub struct PlanOptions {
    pub planner: Planner,
    pub heuristic: HeuristicOptions,
    /// Overrides the problem's k.
    pub k: Option<usize>,
}

const PLAN_KEYS: &[&str] = &[
    "method",
    "generate",
    "penalty_factor",
    "select",
    "candidates",
    "local_maxima",
    "improve",
    "window",
    "seed",
    "time_limit",
    "node_limit",
    "max_routes",
    "k",
];

/// Reads plan options with `ksurv plan`'s defaults and checks.
pub fn plan(o: &Map<String, Value>) -> Result<PlanOptions, ApiError> {
    let f = Fields::new(
        o,
        PLAN_KEYS,
        " (the problem's own fields, such as robots and traps, are edited in the problem)",
    )?;
    let exact = match f.name::<String>("method")?.as_deref() {
        None | Some("heuristic") => false,
        Some("exact") => true,
        Some(m) => {
            return Err(ApiError::field(
                PART,
                "method",
                format!(
                    "unknown method `{}` (expected one of: heuristic, exact)",
                    ksurv::error::excerpt(m)
                ),
            ))
        }
    };
    let node_limit = f.uint("node_limit")?;
    if node_limit.is_some() && !exact {
        return Err(ApiError::field(
            PART,
            "node_limit",
            "applies to method exact only",
        ));
    }
    let d = HeuristicOptions::default();
    let generate = f.name::<Generator>("generate")?.unwrap_or(d.generate);
    let factor = f.number("penalty_factor")?;
    let generate = match (generate, factor) {
        (Generator::Penalty { .. }, f) => Generator::Penalty {
            factor: f.unwrap_or(DEFAULT_PENALTY_FACTOR),
        },
        (g, Some(_)) => {
            return Err(ApiError::field(
                PART,
                "penalty_factor",
                format!("applies to generate penalty only, not {}", g.name()),
            ))
        }
        (g, None) => g,
    };
    if let Generator::Penalty { factor } = generate {
        if !(factor.is_finite() && factor > 1.0) {
            return Err(ApiError::field(
                PART,
                "penalty_factor",
                format!("{factor} must be a number greater than 1"),
            ));
        }
    }
    let heuristic = HeuristicOptions {
        generate,
        select: f.name::<Selector>("select")?.unwrap_or(d.select),
        candidates: f.usize("candidates")?.unwrap_or(d.candidates),
        local_maxima: f.usize("local_maxima")?.unwrap_or(d.local_maxima),
        improve: f.name::<Mode>("improve")?.unwrap_or(d.improve),
        seed: f.uint("seed")?.unwrap_or(d.seed),
        window: f.usize("window")?.unwrap_or(DEFAULT_WINDOW),
        max_routes: f.usize("max_routes")?.unwrap_or(DEFAULT_MAX_ROUTES),
        time_limit: f.time_limit()?,
    };
    heuristic.validate().map_err(ApiError::library)?;
    Ok(PlanOptions {
        planner: if exact {
            Planner::Exact { node_limit }
        } else {
            Planner::Heuristic
        },
        heuristic,
        k: f.usize("k")?,
    })
}

/// The options of `POST /api/eval`: `ksurv eval`'s flags.
pub struct EvalOptions {
    pub method: EvalMethod,
    pub samples: u64,
    pub seed: u64,
    pub time_limit: Option<Duration>,
    pub k: Option<usize>,
}

/// Evaluation methods, as `ksurv eval --method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EvalMethod {
    Exact,
    InclusionExclusion,
    MonteCarlo,
}

/// Reads eval options with `ksurv eval`'s defaults and checks.
pub fn eval(o: &Map<String, Value>) -> Result<EvalOptions, ApiError> {
    let f = Fields::new(o, &["method", "samples", "seed", "time_limit", "k"], "")?;
    let method = match f.name::<String>("method")?.as_deref() {
        None | Some("exact") => EvalMethod::Exact,
        Some("inclusion-exclusion") => EvalMethod::InclusionExclusion,
        Some("monte-carlo") => EvalMethod::MonteCarlo,
        Some(m) => {
            return Err(ApiError::field(
                PART,
                "method",
                format!(
                "unknown method `{}` (expected one of: exact, inclusion-exclusion, monte-carlo)",
                ksurv::error::excerpt(m)
            ),
            ))
        }
    };
    let mc = method == EvalMethod::MonteCarlo;
    for key in ["samples", "seed", "time_limit"] {
        if !mc && o.get(key).is_some_and(|v| !v.is_null()) {
            return Err(ApiError::field(
                PART,
                key,
                "applies to method monte-carlo only",
            ));
        }
    }
    let samples = f.uint("samples")?.unwrap_or(100_000);
    let max = ksurv::eval::monte_carlo::MAX_SAMPLES;
    if samples == 0 {
        return Err(ApiError::field(PART, "samples", "must be at least 1"));
    }
    if samples > max {
        return Err(ApiError::field(
            PART,
            "samples",
            format!("{samples} is over the limit of {max}"),
        ));
    }
    Ok(EvalOptions {
        method,
        samples,
        seed: f.uint("seed")?.unwrap_or(1),
        time_limit: f.time_limit()?,
        k: f.usize("k")?,
    })
}

/// The options of `POST /api/render` and `/api/sample`: the seed of the drawn realisation and
/// the title's k.
pub fn picture(o: &Map<String, Value>, seed_key: &str) -> Result<(u64, Option<usize>), ApiError> {
    let f = Fields::new(o, &[seed_key, "k"], "")?;
    Ok((f.uint(seed_key)?.unwrap_or(1), f.usize("k")?))
}
