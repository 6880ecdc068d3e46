//! The public builder API driven with arbitrary arguments: building, naming paths, checking,
//! evaluating and planning may fail with an error, but never panic.

use ksurv::plan::generate::Generator;
use ksurv::{ExactOptions, Method, Neighborhood, PlanOptions, Problem, ProblemBuilder, VertexRef};
use proptest::prelude::*;

/// Numbers in `range` mostly, else hostile ones.
fn number_in(range: std::ops::Range<f64>) -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => range,
        1 => hostile(),
    ]
}

fn number() -> impl Strategy<Value = f64> {
    number_in(-2.0..8.0)
}

/// Numbers that break naive code.
fn hostile() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => -2.0..8.0f64,
        1 => prop::sample::select(vec![
            0.0,
            -0.0,
            1.0,
            1e-300,
            1e300,
            -1e300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ]),
    ]
}

fn vertex() -> impl Strategy<Value = VertexRef> {
    prop_oneof![
        3 => (0u32..12).prop_map(VertexRef::Id),
        1 => Just(VertexRef::Id(u32::MAX)),
        6 => (0usize..5, 0usize..4).prop_map(|(x, y)| VertexRef::Cell(x, y)),
        1 => Just(VertexRef::Cell(usize::MAX, 0)),
        2 => (number(), number()).prop_map(|(x, y)| VertexRef::World(x, y)),
        1 => (number(), number()).prop_map(|(x, y)| VertexRef::LonLat(x, y)),
    ]
}

#[derive(Debug, Clone)]
enum MapArg {
    None,
    Grid(Vec<String>, Neighborhood),
    Graph(Vec<[f64; 2]>, Vec<(u32, u32)>),
    MissingFile,
}

fn map() -> impl Strategy<Value = MapArg> {
    let cell = prop::sample::select(vec!['.', '.', '.', '.', '.', '@', 'G', 'T']);
    // Mostly rectangles, sometimes a ragged row or an empty grid.
    let rows = (0usize..6, 0usize..5).prop_flat_map(move |(w, h)| {
        let row = prop_oneof![
            60 => prop::collection::vec(cell.clone(), w.max(1)..=w.max(1)),
            1 => prop::collection::vec(cell.clone(), 0..7),
        ];
        prop::collection::vec(row, h.max(1)..=h.max(1))
    });
    let rows = rows.prop_map(|rs| rs.into_iter().map(|r| r.into_iter().collect()).collect());
    let neighborhood = prop::sample::select(vec![Neighborhood::Four, Neighborhood::Eight]);
    prop_oneof![
        1 => Just(MapArg::None),
        12 => (rows, neighborhood).prop_map(|(r, n)| MapArg::Grid(r, n)),
        3 => prop::collection::vec((number(), number()).prop_map(|(x, y)| [x, y]), 1..8)
            .prop_flat_map(|v| {
                let n = v.len() as u32;
                let end = prop_oneof![20 => 0..n, 1 => 0..n + 3];
                let edges = prop::collection::vec((end.clone(), end), 0..12);
                (Just(v), edges)
            })
            .prop_map(|(v, e)| MapArg::Graph(v, e)),
        1 => Just(MapArg::MissingFile),
        // The empty grid.
        1 => Just(MapArg::Grid(Vec::new(), Neighborhood::Four)),
    ]
}

#[derive(Debug, Clone)]
enum TrapArg {
    None,
    Disc(f64, f64),
    VariableDisc(f64, f64),
    Fixed(Vec<(Vec<VertexRef>, f64)>),
    Variable(Vec<Vec<(Vec<VertexRef>, f64)>>),
}

fn traps() -> impl Strategy<Value = TrapArg> {
    let p = || number_in(0.0..1.0);
    let shape = move || (prop::collection::vec(vertex(), 0..4), number_in(0.0..0.5));
    prop_oneof![
        1 => Just(TrapArg::None),
        4 => (number_in(0.0..3.0), p()).prop_map(|(r, p)| TrapArg::Disc(r, p)),
        2 => (number_in(0.0..3.0), p()).prop_map(|(r, p)| TrapArg::VariableDisc(r, p)),
        2 => prop::collection::vec(shape(), 0..5).prop_map(TrapArg::Fixed),
        2 => prop::collection::vec(prop::collection::vec(shape(), 0..3), 0..4)
            .prop_map(TrapArg::Variable),
    ]
}

fn robots() -> impl Strategy<Value = Vec<(usize, VertexRef, VertexRef)>> {
    let count = prop_oneof![16 => 0usize..4, 1 => Just(usize::MAX), 1 => Just(2_000_000)];
    prop::collection::vec((count, vertex(), vertex()), 0..3)
}

fn builder(
    m: &MapArg,
    t: &TrapArg,
    r: &[(usize, VertexRef, VertexRef)],
    k: Option<usize>,
) -> ProblemBuilder {
    let mut b = Problem::builder().label("prop");
    b = match m {
        MapArg::None => b,
        MapArg::Grid(rows, n) => b.grid(rows, *n),
        MapArg::Graph(v, e) => b.graph(v.clone(), e),
        MapArg::MissingFile => b.movingai("/nonexistent/ksurv.map", Neighborhood::Four),
    };
    b = match t {
        TrapArg::None => b,
        TrapArg::Disc(r, p) => b.disc_traps(*r, *p),
        TrapArg::VariableDisc(r, p) => b.variable_disc_traps(*r, *p),
        TrapArg::Fixed(ts) => b.fixed_traps(ts.clone()),
        TrapArg::Variable(ts) => b.variable_traps(ts.clone()),
    };
    for &(count, s, g) in r {
        b = b.robots(count, s, g);
    }
    match k {
        Some(k) => b.k(k),
        None => b,
    }
}

/// A grid map, its robots and walks to name as paths.
type GridCase = (
    MapArg,
    Vec<(usize, VertexRef, VertexRef)>,
    Vec<Vec<VertexRef>>,
);

/// A grid of `w × h` mostly free cells, and vertices mostly inside it.
fn grid_case() -> impl Strategy<Value = GridCase> {
    (2usize..7, 1usize..5).prop_flat_map(|(w, h)| {
        let cell = prop::sample::select(vec!['.', '.', '.', '.', '.', '.', '@']);
        let rows = prop::collection::vec(prop::collection::vec(cell, w..=w), h..=h)
            .prop_map(|rs| rs.into_iter().map(|r| r.into_iter().collect()).collect());
        let neighborhood = prop::sample::select(vec![Neighborhood::Four, Neighborhood::Eight]);
        let inside = move || {
            prop_oneof![
                8 => (0..w, 0..h).prop_map(|(x, y)| VertexRef::Cell(x, y)),
                2 => (0.0..w as f64, 0.0..h as f64).prop_map(|(x, y)| VertexRef::World(x, y)),
                1 => vertex(),
            ]
        };
        let robots = prop::collection::vec((1usize..4, inside(), inside()), 1..3);
        let walk = prop::collection::vec(prop::collection::vec(inside(), 1..12), 0..5);
        (rows, neighborhood, robots, walk)
            .prop_map(|(r, n, robots, walk)| (MapArg::Grid(r, n), robots, walk))
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn mostly_valid_grids_never_panic(
        (m, r, walks) in grid_case(),
        t in traps(),
        k in prop::option::of(0usize..5),
        robot in 0usize..6,
        samples in 0u64..200,
    ) {
        exercise(&m, &t, &r, k, &walks, robot, samples)?;
    }

    #[test]
    fn the_builder_never_panics(
        m in map(),
        t in traps(),
        r in robots(),
        k in prop::option::of(0usize..4),
        walks in prop::collection::vec(prop::collection::vec(vertex(), 0..8), 0..5),
        robot in 0usize..6,
        samples in 0u64..200,
    ) {
        exercise(&m, &t, &r, k, &walks, robot, samples)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn any_plan_options_plan_or_fail_cleanly(
        factor in number(),
        generator in 0usize..3,
        candidates in 0usize..6,
        local_maxima in 0usize..3,
        max_routes in 0usize..30,
        window in 0usize..6,
        seed in any::<u64>(),
    ) {
        let problem = Problem::builder()
            .grid(&["....", ".@@.", "...."], Neighborhood::Eight)
            .disc_traps(1.5, 0.05)
            .robots(3, (0, 1), (3, 1))
            .k(2)
            .build()
            .unwrap();
        let generate = [
            Generator::RandomTree,
            Generator::Penalty { factor },
            Generator::KShortest,
        ][generator];
        let opts = PlanOptions {
            generate,
            candidates,
            local_maxima,
            max_routes,
            window,
            seed,
            ..Default::default()
        };
        if let Ok(plan) = problem.plan(&opts) {
            prop_assert!(opts.validate().is_ok());
            prop_assert!(problem.evaluate(&plan.paths, Method::Exact).is_ok());
        }
    }
}

/// Builds the problem and, when it builds, names, checks, evaluates and plans paths on it.
fn exercise(
    m: &MapArg,
    t: &TrapArg,
    r: &[(usize, VertexRef, VertexRef)],
    k: Option<usize>,
    walks: &[Vec<VertexRef>],
    robot: usize,
    samples: u64,
) -> Result<(), TestCaseError> {
    let Ok(problem) = builder(m, t, r, k).build() else {
        return Ok(());
    };
    prop_assert!(problem.k >= 1 && problem.k <= problem.n());
    let paths: Vec<Vec<u32>> = walks
        .iter()
        .filter_map(|w| problem.path(w.iter().copied()).ok())
        .collect();
    for p in &paths {
        let _ = problem.check_path(robot, p);
    }
    let _ = problem.evaluate(&paths, Method::Exact);
    if problem.n() <= 4 && problem.map.graph.num_vertices() <= 40 {
        let _ = problem.evaluate(&paths, Method::InclusionExclusion);
        let _ = problem.evaluate(&paths, Method::MonteCarlo { samples, seed: 1 });
        let opts = PlanOptions {
            generate: Generator::Penalty { factor: 2.0 },
            candidates: 4,
            local_maxima: 1,
            ..Default::default()
        };
        if let Ok(plan) = problem.plan(&opts) {
            for method in [Method::Exact, Method::InclusionExclusion] {
                let e = problem.evaluate(&plan.paths, method);
                prop_assert!(e.is_ok(), "a plan's paths evaluate: {e:?}");
            }
            let _ = problem.evaluate(&plan.paths, Method::MonteCarlo { samples, seed: 2 });
        }
        let exact = ExactOptions {
            node_limit: Some(64),
            ..Default::default()
        };
        if let Ok(out) = problem.solve(&exact) {
            prop_assert!(problem.evaluate(&out.paths, Method::Exact).is_ok());
        }
    }
    Ok(())
}
