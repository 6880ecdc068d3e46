//! ROS `map_server` occupancy maps: a small YAML file plus a PGM or PNG image.
//!
//! Robots in ROS navigate on such maps, so ksurv reads them as they are saved by `map_saver`
//! (ROS 1 `map_server`, ROS 2 `nav2_map_server`). Every free cell becomes a grid vertex, with the
//! same 4- or 8-neighbourhood as MovingAI grids ([`super::grid::build`]); coordinates are world
//! metres, y up: the centre of the cell in image column `x`, row `y` (from the top) is
//! `origin + resolution · (x + ½, H − y − ½)`.
//!
//! The work is split by job: [`yaml`] reads the YAML file, [`raster`] decodes the image and
//! [`occupancy`] decides which cells are free; this module finds the files and builds the grid.

pub mod occupancy;
pub mod raster;
pub mod yaml;

pub use occupancy::free_mask;
pub use raster::{decode_image, decode_pgm, decode_png, Raster};
pub use yaml::{parse_yaml, Mode, RosYaml, MAX_YAML_BYTES};

use super::grid::{self, GridFrame};
use super::{Map, MAX_CELLS};
use crate::maps::files::Opened;
use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// Loads a ROS `map_server` map: the YAML file at `path` and the image it names.
///
/// `neighborhood` is 4 or 8 (diagonals never cut a blocked corner). Vertices are the free cells,
/// numbered row-major from the top-left of the image; [`yaml`], [`raster`] and [`occupancy`]
/// give the exact rules.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("ksurv-ros-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// // 3x2 image: white (free), black (occupied), grey 205 (unknown) on the top row.
/// std::fs::write(dir.join("m.pgm"), b"P2 3 2 255\n254 0 205\n254 254 254\n").unwrap();
/// std::fs::write(dir.join("m.yaml"), "image: m.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\n\
///     negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n").unwrap();
/// let map = ksurv::maps::ros::load_ros(&dir.join("m.yaml"), 4).unwrap();
/// assert_eq!(map.graph.num_vertices(), 4);
/// assert_eq!(map.graph.num_edges(), 3);
/// assert_eq!(map.graph.coord(0), [-0.75, 2.75]); // top-left cell centre, y up
/// assert_eq!(map.graph.edge_length(0, 1), Some(0.5));
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn load_ros(path: &Path, neighborhood: u8) -> Result<Map> {
    check_neighborhood(neighborhood, &path.display().to_string())?;
    read_ros(super::open_path(path)?, neighborhood, |image, _| {
        super::open_path(&image_path(path, image))
    })
}

/// Largest image read, in bytes: 8 per cell of the largest map (16-bit RGBA) and 64 KiB.
const MAX_IMAGE_BYTES: u64 = (MAX_CELLS as u64) * 8 + (1 << 16);

/// [`load_ros`] of an opened YAML file; `open_image(image, yaml_label)` opens the image it names
/// (as written), its errors naming the YAML file.
pub(crate) fn read_ros(
    yaml: Opened,
    neighborhood: u8,
    open_image: impl FnOnce(&str, &str) -> Result<Opened>,
) -> Result<Map> {
    let label = yaml.label.clone();
    check_neighborhood(neighborhood, &label)?;
    let bytes = super::read_opened(yaml, MAX_YAML_BYTES)?;
    let text = std::str::from_utf8(&bytes)
        .map_err(|e| Error::input(&label, "", format!("not UTF-8 text: {e}")))?;
    let yaml = parse_yaml(text, &label)?;
    let image = open_image(&yaml.image, &label).map_err(|e| match e {
        Error::Io { file, source } => Error::input(
            &label,
            "image",
            format!("cannot read `{}` ({file}): {source}", yaml.image),
        ),
        Error::Input { file, message, .. } if message == crate::maps::files::IS_A_DIRECTORY => {
            Error::input(
                &label,
                "image",
                format!("`{}` ({file}) is not a file", yaml.image),
            )
        }
        other => other,
    })?;
    let image_label = image.label.clone();
    let data = super::read_opened(image, MAX_IMAGE_BYTES)?;
    let raster = decode_image(&data, &image_label)?;
    let passable = free_mask(&raster, &yaml);
    let frame = GridFrame::World {
        resolution: yaml.resolution,
        origin: [yaml.origin[0], yaml.origin[1]],
    };
    grid::build(raster.width, raster.height, &passable, neighborhood, frame)
}

fn check_neighborhood(neighborhood: u8, label: &str) -> Result<()> {
    if neighborhood != 4 && neighborhood != 8 {
        return Err(Error::input(
            label,
            "neighborhood",
            format!("{neighborhood} must be 4 or 8"),
        ));
    }
    Ok(())
}

fn image_path(yaml_path: &Path, image: &str) -> PathBuf {
    let p = Path::new(image);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        yaml_path.parent().unwrap_or(Path::new("")).join(p)
    }
}
