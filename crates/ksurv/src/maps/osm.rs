//! OpenStreetMap readers. Written in issue D.

use super::Map;
use crate::{Error, Result};
use std::path::Path;

/// Loads an OSM map. (Being written: issue D.)
pub fn load_osm(path: &Path, _spacing: Option<f64>) -> Result<Map> {
    Err(Error::input(path.display(), "map.osm", "OSM maps are not supported yet"))
}
