//! ROS `map_server` occupancy maps (YAML + PGM/PNG). Written in issue D.

use super::Map;
use crate::{Error, Result};
use std::path::Path;

/// Loads a ROS map. (Being written: issue D.)
pub fn load_ros(path: &Path, _neighborhood: u8) -> Result<Map> {
    Err(Error::input(path.display(), "map.ros", "ROS maps are not supported yet"))
}
