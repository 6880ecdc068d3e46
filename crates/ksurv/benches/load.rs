//! Map loading times on the real data in the repository's `data/` folder: the OSM target is andorra.osm.pbf
//! with spacing 25 m in at most 1 s (release). Run with `cargo bench --bench load -- --quick`.

use criterion::{criterion_group, criterion_main, Criterion};
use ksurv::maps::{osm, ros};
use std::path::{Path, PathBuf};
use std::time::Duration;

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data")
        .join(rel)
}

fn load(c: &mut Criterion) {
    let mut g = c.benchmark_group("load");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    for (name, file, spacing) in [
        (
            "andorra.osm.pbf spacing 25",
            "osm/andorra.osm.pbf",
            Some(25.0),
        ),
        ("andorra.osm.pbf", "osm/andorra.osm.pbf", None),
        ("monaco.osm.gz spacing 25", "osm/monaco.osm.gz", Some(25.0)),
        ("bautzen.osm spacing 25", "osm/bautzen.osm", Some(25.0)),
    ] {
        let path = data(file);
        g.bench_function(name, |b| b.iter(|| osm::load_osm(&path, spacing).unwrap()));
    }
    for (name, file) in [
        ("depot.yaml 8", "ros/nav2/depot.yaml"),
        ("turtlebot3 map.yaml 8", "ros/turtlebot3/map.yaml"),
    ] {
        let path = data(file);
        g.bench_function(name, |b| b.iter(|| ros::load_ros(&path, 8).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, load);
criterion_main!(benches);
