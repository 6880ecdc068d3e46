//! The attacker oracle: `ksurv plan` on a defended problem, cached per placement, and its
//! certification by the complete search; and the progress sink that carries the search's
//! stage, its best value and its deadlines into every plan it runs.

use super::{defended, DefenceHazard};
use crate::eval::{evaluate, Method};
use crate::graph::VertexId;
use crate::plan::exact::{self, ExactOptions, ExactOutcome};
use crate::plan::heuristic::HeuristicOptions;
use crate::plan::{heuristic_method, plan_report, Planner};
use crate::problem::Problem;
use crate::progress::{Progress, Stage, Update};
use crate::report::{ExactMethod, MethodReport, Phase, Report};
use crate::Result;
use std::collections::HashMap;
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// What the search is doing, for the reports it forwards.
#[derive(Debug, Clone, Copy)]
struct State {
    stage: Stage,
    fraction: Option<f64>,
    best: Option<f64>,
    deadline: Option<Instant>,
}

/// The search's progress sink: forwards every report (its own and those of the plans it runs)
/// with the search's stage and best value, and stops the plans at the search's deadline or
/// when the outer sink asks.
pub(super) struct Tracker<'a> {
    outer: &'a dyn Progress,
    robots: usize,
    state: Mutex<State>,
    stopped: AtomicBool,
    /// How many reports were answered `false`.
    cuts: AtomicUsize,
}

impl<'a> Tracker<'a> {
    pub(super) fn new(outer: &'a dyn Progress, robots: usize) -> Tracker<'a> {
        Tracker {
            outer,
            robots,
            state: Mutex::new(State {
                stage: Stage::Generation,
                fraction: None,
                best: None,
                deadline: None,
            }),
            stopped: AtomicBool::new(false),
            cuts: AtomicUsize::new(0),
        }
    }

    fn state(&self) -> std::sync::MutexGuard<'_, State> {
        self.state
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Sets the stage and how far it is.
    pub(super) fn stage(&self, stage: Stage, fraction: Option<f64>) {
        let mut s = self.state();
        s.stage = stage;
        s.fraction = fraction;
    }

    /// Sets the best defence value so far.
    pub(super) fn best(&self, best: f64) {
        self.state().best = Some(best);
    }

    /// Sets (or clears) the deadline of the current phase.
    pub(super) fn deadline(&self, deadline: Option<Instant>) {
        self.state().deadline = deadline;
    }

    /// Time left before the current deadline (`None`: no deadline).
    pub(super) fn remaining(&self) -> Option<std::time::Duration> {
        self.state()
            .deadline
            .map(|d| d.saturating_duration_since(Instant::now()))
    }

    /// Did the outer sink ask to stop?
    pub(super) fn stopped(&self) -> bool {
        self.stopped.load(Ordering::Relaxed)
    }

    /// How many times a deadline or a stop has cut something short.
    pub(super) fn cuts(&self) -> usize {
        self.cuts.load(Ordering::Relaxed)
    }

    /// Reports the search's own progress; `false` when it must stop (asked to, or past the
    /// deadline).
    pub(super) fn go_on(&self) -> bool {
        let s = *self.state();
        self.forward(&s, None)
    }

    fn forward(&self, s: &State, bound: Option<f64>) -> bool {
        if self.stopped() {
            self.cuts.fetch_add(1, Ordering::Relaxed);
            return false;
        }
        let update = Update {
            stage: s.stage,
            fraction: s.fraction,
            best: s.best,
            bound,
            robots: self.robots,
        };
        if !self.outer.update(&update) {
            self.stopped.store(true, Ordering::Relaxed);
            self.cuts.fetch_add(1, Ordering::Relaxed);
            return false;
        }
        if s.deadline.is_some_and(|d| Instant::now() >= d) {
            self.cuts.fetch_add(1, Ordering::Relaxed);
            return false;
        }
        true
    }
}

impl Progress for Tracker<'_> {
    fn update(&self, u: &Update) -> bool {
        let s = *self.state();
        self.forward(&s, u.bound.filter(|_| s.stage == Stage::Search))
    }
}

/// One attacker plan against a placement.
#[derive(Debug, Clone)]
pub(super) struct Plan {
    /// One path per robot.
    pub paths: Vec<Vec<VertexId>>,
    /// Its `Survive_k` on the defended problem.
    pub value: f64,
    /// `ksurv plan`'s output object for it.
    pub report: Report,
    /// Wall-clock milliseconds of the plan.
    pub ms: f64,
    /// Did a deadline or a stop cut it short (its report's `method.stopped_early`)?
    pub cut: bool,
}

/// A plan and what the complete search proved about it.
#[derive(Debug, Clone)]
pub(super) struct Certified {
    /// The reported plan: the heuristic's, or the complete search's where it found better.
    pub report: Report,
    /// Its paths.
    pub paths: Vec<Vec<VertexId>>,
    /// A proven bound on the attacker's optimum, where the search ran.
    pub upper: Option<f64>,
    /// Did the search prove the optimum?
    pub optimal: bool,
    /// The `ksurv plan` flags that reproduce `report` on the defended problem.
    pub flags: String,
}

/// The attacker: plans per placement (site indices), cached.
pub(super) struct Attacker<'a> {
    pub problem: &'a Problem,
    pub sites: &'a [VertexId],
    pub hazard: &'a DefenceHazard,
    /// The search's attacker (no time limit).
    pub search: HeuristicOptions,
    /// The reported attacker (`ksurv plan`'s options as given).
    pub report: HeuristicOptions,
    pub tracker: &'a Tracker<'a>,
    cache: HashMap<(Vec<VertexId>, bool), Rc<Plan>>,
    /// Plans made (cache misses).
    pub plans: usize,
    /// The longest plan against a placement that ran to its end.
    pub longest: Duration,
}

impl<'a> Attacker<'a> {
    pub(super) fn new(
        problem: &'a Problem,
        sites: &'a [VertexId],
        hazard: &'a DefenceHazard,
        report: HeuristicOptions,
        tracker: &'a Tracker<'a>,
    ) -> Attacker<'a> {
        Attacker {
            problem,
            sites,
            hazard,
            search: HeuristicOptions {
                time_limit: None,
                ..report
            },
            report,
            tracker,
            cache: HashMap::new(),
            plans: 0,
            longest: Duration::ZERO,
        }
    }

    /// The placement's vertices, ascending (the order of the appended hazards).
    pub(super) fn vertices(&self, placement: &[usize]) -> Vec<VertexId> {
        let mut v: Vec<VertexId> = placement.iter().map(|&i| self.sites[i]).collect();
        v.sort_unstable();
        v
    }

    /// The defended problem of a placement.
    pub(super) fn problem_for(&self, placement: &[usize]) -> Result<Problem> {
        defended(self.problem, &self.vertices(placement), self.hazard)
    }

    /// Has the attacker (of the search, or the reported one) planned against this placement?
    pub(super) fn planned(&self, placement: &[usize], reported: bool) -> bool {
        self.cache
            .contains_key(&(self.vertices(placement), reported || self.same()))
    }

    fn same(&self) -> bool {
        self.search == self.report
    }

    /// The attacker's plan against `placement`: the reported attacker's (`reported`) or the
    /// search's. Plans cut short by a stop or a deadline are not kept, and their reports say
    /// `stopped_early`.
    pub(super) fn plan(&mut self, placement: &[usize], reported: bool) -> Result<Rc<Plan>> {
        let key = (self.vertices(placement), reported || self.same());
        if let Some(p) = self.cache.get(&key) {
            return Ok(p.clone());
        }
        let opts = if key.1 { self.report } else { self.search };
        let problem = self.problem_for(placement)?;
        let started = Instant::now();
        let cuts = self.tracker.cuts();
        let out = plan_report(&problem, problem.k, Planner::Heuristic, &opts, self.tracker)?;
        let elapsed = started.elapsed();
        self.plans += 1;
        let cut = self.tracker.cuts() != cuts;
        let mut report = out.report;
        if cut {
            // As `ksurv plan` marks a plan that its time limit stopped.
            if let Some(MethodReport::Heuristic(m)) = &mut report.method {
                m.stopped_early = Some(true);
            }
        } else if !placement.is_empty() {
            self.longest = self.longest.max(elapsed);
        }
        let plan = Rc::new(Plan {
            value: report.survivability,
            paths: out.paths,
            report,
            ms: elapsed.as_secs_f64() * 1e3,
            cut,
        });
        if !cut {
            self.cache.insert(key, plan.clone());
        }
        Ok(plan)
    }

    /// The complete search on a placement's problem, seeded with `incumbent`; `None` where it
    /// does not apply (too many robots, a profile it refuses).
    pub(super) fn solve(
        &self,
        placement: &[usize],
        incumbent: &[Vec<VertexId>],
        eo: &ExactOptions,
    ) -> Result<Option<ExactOutcome>> {
        let problem = self.problem_for(placement)?;
        if exact::check(&problem, problem.k).is_err() {
            return Ok(None);
        }
        Ok(exact::solve_with_progress(&problem, problem.k, eo, Some(incumbent), self.tracker).ok())
    }

    /// Certifies the reported attacker's plan `plan` against `placement` with the complete
    /// search (`eo`; `None`: no search). Where the search finds a better plan, that plan is
    /// reported, as `ksurv plan --method exact` reports it.
    pub(super) fn certify(
        &self,
        placement: &[usize],
        plan: &Plan,
        eo: Option<&ExactOptions>,
    ) -> Result<Certified> {
        let mut flags = attacker_flags(&self.report);
        let plain = Certified {
            report: plan.report.clone(),
            paths: plan.paths.clone(),
            upper: None,
            optimal: false,
            flags: flags.clone(),
        };
        let Some(eo) = eo else { return Ok(plain) };
        let Some(out) = self.solve(placement, &plan.paths, eo)? else {
            return Ok(plain);
        };
        if out.survivability <= plan.value + 1e-12 {
            return Ok(Certified {
                upper: Some(out.upper_bound.max(plan.value).min(1.0)),
                optimal: out.optimal,
                ..plain
            });
        }
        // As `plan_report` with `Planner::Exact` builds it.
        let problem = self.problem_for(placement)?;
        let ev = evaluate(
            &problem.traps,
            &problem.map.graph,
            &out.paths,
            problem.k,
            Method::Exact,
        )?;
        let mut report = Report::new(&problem, problem.k, &out.paths, &ev);
        report.method = Some(MethodReport::Exact(ExactMethod {
            incumbent: heuristic_method(&self.report),
            name: "exact".into(),
            node_limit: eo.node_limit,
            nodes: out.nodes,
            stopped_early: !out.optimal,
            time_limit: self.report.time_limit.map(|t| t.as_secs_f64()),
        }));
        report.phases = Some(vec![
            Phase {
                name: "heuristic".into(),
                ms: (plan.ms * 1e3).round() / 1e3,
                survivability: Some(plan.value),
            },
            Phase {
                name: "search".into(),
                ms: (out.elapsed.as_secs_f64() * 1e6).round() / 1e3,
                survivability: Some(out.survivability),
            },
        ]);
        report.optimal = out.optimal;
        let upper = if out.optimal {
            report.survivability
        } else {
            out.upper_bound.max(report.survivability)
        };
        report.upper_bound = Some(upper);
        if let Some(n) = eo.node_limit {
            flags.push_str(&format!(" --method exact --node-limit {n}"));
        } else {
            flags.push_str(" --method exact");
        }
        Ok(Certified {
            report,
            paths: out.paths,
            upper: Some(upper),
            optimal: out.optimal,
            flags,
        })
    }
}

/// The `ksurv plan` flags of heuristic options: `--seed S`, and every option that differs
/// from the default.
pub(super) fn attacker_flags(o: &HeuristicOptions) -> String {
    use crate::plan::generate::Generator;
    let d = HeuristicOptions::default();
    let mut f = format!("--seed {}", o.seed);
    if o.generate.name() != d.generate.name() {
        f.push_str(&format!(" --generate {}", o.generate.name()));
    }
    if let Generator::Penalty { factor } = o.generate {
        if factor != crate::plan::names::DEFAULT_PENALTY_FACTOR {
            f.push_str(&format!(" --penalty-factor {factor}"));
        }
    }
    if o.select != d.select {
        f.push_str(&format!(" --select {}", o.select.name()));
    }
    if o.improve != d.improve {
        f.push_str(&format!(" --improve {}", o.improve.name()));
    }
    for (name, v, dv) in [
        ("--candidates", o.candidates, d.candidates),
        ("--local-maxima", o.local_maxima, d.local_maxima),
        ("--window", o.window, d.window),
        ("--max-routes", o.max_routes, d.max_routes),
    ] {
        if v != dv {
            f.push_str(&format!(" {name} {v}"));
        }
    }
    if let Some(t) = o.time_limit {
        f.push_str(&format!(" --time-limit {}", t.as_secs_f64()));
    }
    f
}
