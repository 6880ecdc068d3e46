//! Grid maps: MovingAI `.map` files and inline `"grid"` rows (and, through `ros`, occupancy grids).
//!
//! One vertex per passable cell (`.`, `G`, `S`), numbered row-major from the top-left. The
//! 4-neighbourhood has unit edges; the 8-neighbourhood adds diagonals of length √2 that never cut
//! a blocked corner (both orthogonal cells must be passable), as in the MovingAI benchmarks.

use super::files::Opened;
use super::{Map, MapKind, MAX_CELLS};
use crate::graph::{Graph, VertexId};
use crate::{Error, Result};
use std::path::Path;

/// Which neighbours a grid cell is joined to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Neighborhood {
    /// The four orthogonal neighbours, at distance 1 (the paper's setting).
    #[default]
    Four,
    /// The four orthogonal and the four diagonal neighbours (√2), never cutting a blocked
    /// corner.
    Eight,
}

impl Neighborhood {
    /// 4 or 8, as written in problem files.
    ///
    /// ```
    /// use ksurv::maps::grid::Neighborhood;
    /// assert_eq!(Neighborhood::Eight.degree(), 8);
    /// assert_eq!(Neighborhood::from_degree(4), Some(Neighborhood::Four));
    /// assert_eq!(Neighborhood::from_degree(6), None);
    /// ```
    pub fn degree(self) -> u8 {
        match self {
            Neighborhood::Four => 4,
            Neighborhood::Eight => 8,
        }
    }

    /// The neighbourhood of degree 4 or 8.
    pub fn from_degree(degree: u8) -> Option<Neighborhood> {
        match degree {
            4 => Some(Neighborhood::Four),
            8 => Some(Neighborhood::Eight),
            _ => None,
        }
    }
}

/// How grid cells map to coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GridFrame {
    /// Cell `[x, y]`: column `x`, row `y` from the top (MovingAI and inline grids).
    Cells,
    /// World metres, y up: cell centre `origin + resolution · (x + ½, H − y − ½)` (ROS).
    World {
        /// Metres per cell.
        resolution: f64,
        /// World position of the lower-left corner of the image.
        origin: [f64; 2],
    },
}

/// Grid data kept beside the graph: the cell layout, for notation and drawing.
#[derive(Debug, Clone)]
pub struct GridInfo {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Vertex of each cell (row-major), `u32::MAX` for blocked cells.
    pub vertex_of_cell: Vec<VertexId>,
    /// Cell index (row-major) of each vertex.
    pub cell_of_vertex: Vec<u32>,
    /// 4 or 8.
    pub neighborhood: u8,
    /// Coordinate frame.
    pub frame: GridFrame,
}

impl GridInfo {
    /// Is cell `(x, y)` passable?
    pub fn passable(&self, x: usize, y: usize) -> bool {
        x < self.width && y < self.height && self.vertex_of_cell[y * self.width + x] != u32::MAX
    }

    /// The `(column, row)` of vertex `v`.
    pub fn cell(&self, v: VertexId) -> (usize, usize) {
        let c = self.cell_of_vertex[v as usize] as usize;
        (c % self.width, c / self.width)
    }

    /// Size of one cell in coordinate units.
    pub fn cell_size(&self) -> f64 {
        match self.frame {
            GridFrame::Cells => 1.0,
            GridFrame::World { resolution, .. } => resolution,
        }
    }

    /// Coordinates of the centre of cell `(x, y)`.
    pub fn cell_coord(&self, x: usize, y: usize) -> [f64; 2] {
        match self.frame {
            GridFrame::Cells => [x as f64, y as f64],
            GridFrame::World { resolution, origin } => [
                origin[0] + resolution * (x as f64 + 0.5),
                origin[1] + resolution * ((self.height - y) as f64 - 0.5),
            ],
        }
    }

    /// The vertex of cell `[x, y]` given as numbers (the JSON notation of cell grids).
    pub(crate) fn resolve_cell(&self, xy: [f64; 2]) -> std::result::Result<VertexId, String> {
        if xy[0].fract() != 0.0 || xy[1].fract() != 0.0 || xy[0] < 0.0 || xy[1] < 0.0 {
            return Err(format!(
                "cell [{}, {}] is not a pair of non-negative integers",
                xy[0], xy[1]
            ));
        }
        self.cell_vertex(xy[0] as usize, xy[1] as usize)
    }

    /// The vertex of the free cell `(x, y)`, or why there is none.
    ///
    /// ```
    /// let map = ksurv::maps::grid::from_rows(&[".@".into()], 4, "x", "grid").unwrap();
    /// let info = map.grid().unwrap();
    /// assert_eq!(info.cell_vertex(0, 0), Ok(0));
    /// assert_eq!(info.cell_vertex(1, 0).unwrap_err(), "cell [1, 0] is blocked, not a free vertex");
    /// assert_eq!(info.cell_vertex(0, 1).unwrap_err(), "cell [0, 1] is outside the 2x1 grid");
    /// ```
    pub fn cell_vertex(&self, x: usize, y: usize) -> std::result::Result<VertexId, String> {
        if x >= self.width || y >= self.height {
            return Err(format!(
                "cell [{x}, {y}] is outside the {}x{} grid",
                self.width, self.height
            ));
        }
        if !self.passable(x, y) {
            return Err(format!("cell [{x}, {y}] is blocked, not a free vertex"));
        }
        Ok(self.vertex_of_cell[y * self.width + x])
    }
}

/// Builds the grid graph of a passability mask (row-major, `width × height`). `neighborhood` is
/// 8 for the 8-neighbourhood, anything else for the 4-neighbourhood
/// ([`Neighborhood::degree`]).
///
/// Errors when the mask does not have `width × height` entries or when that exceeds
/// [`MAX_CELLS`].
///
/// Complexity: `O(width · height)`.
///
/// ```
/// use ksurv::maps::grid::{build, GridFrame};
/// let map = build(2, 2, &[true, true, true, false], 8, GridFrame::Cells).unwrap();
/// assert_eq!(map.graph.num_vertices(), 3);
/// assert_eq!(map.graph.num_edges(), 2); // no diagonal: it would cut the blocked corner
/// assert!(build(2, 2, &[true; 3], 4, GridFrame::Cells).is_err());
/// ```
pub fn build(
    width: usize,
    height: usize,
    passable: &[bool],
    neighborhood: u8,
    frame: GridFrame,
) -> Result<Map> {
    let cells = width
        .checked_mul(height)
        .filter(|&c| c <= MAX_CELLS)
        .ok_or_else(|| {
            Error::input(
                "<grid>",
                "",
                format!("{width}x{height} cells exceed the limit of {MAX_CELLS}"),
            )
        })?;
    if passable.len() != cells {
        return Err(Error::input(
            "<grid>",
            "",
            format!(
                "the mask has {} entries, a {width}x{height} grid has {cells}",
                passable.len()
            ),
        ));
    }
    let mut vertex_of_cell = vec![u32::MAX; width * height];
    let mut cell_of_vertex = Vec::new();
    for (c, &p) in passable.iter().enumerate() {
        if p {
            vertex_of_cell[c] = cell_of_vertex.len() as u32;
            cell_of_vertex.push(c as u32);
        }
    }
    let mut info = GridInfo {
        width,
        height,
        vertex_of_cell,
        cell_of_vertex,
        neighborhood,
        frame,
    };
    let unit = info.cell_size();
    let coords: Vec<[f64; 2]> = info
        .cell_of_vertex
        .iter()
        .map(|&c| info.cell_coord(c as usize % width, c as usize / width))
        .collect();
    let mut edges = Vec::new();
    for (v, &c) in info.cell_of_vertex.iter().enumerate() {
        let (x, y) = (c as usize % width, c as usize / width);
        let v = v as VertexId;
        let at = |x: usize, y: usize| info.vertex_of_cell[y * width + x];
        if x + 1 < width && at(x + 1, y) != u32::MAX {
            edges.push((v, at(x + 1, y), unit));
        }
        if y + 1 < height && at(x, y + 1) != u32::MAX {
            edges.push((v, at(x, y + 1), unit));
        }
        if neighborhood == 8 && y + 1 < height {
            let diag = unit * std::f64::consts::SQRT_2;
            if x + 1 < width
                && at(x + 1, y + 1) != u32::MAX
                && at(x + 1, y) != u32::MAX
                && at(x, y + 1) != u32::MAX
            {
                edges.push((v, at(x + 1, y + 1), diag));
            }
            if x > 0
                && at(x - 1, y + 1) != u32::MAX
                && at(x - 1, y) != u32::MAX
                && at(x, y + 1) != u32::MAX
            {
                edges.push((v, at(x - 1, y + 1), diag));
            }
        }
    }
    info.neighborhood = neighborhood;
    Ok(Map {
        graph: Graph::from_edges(coords, &edges),
        kind: MapKind::Grid(info),
    })
}

/// Is this MovingAI character passable?
pub fn is_passable(ch: u8) -> bool {
    matches!(ch, b'.' | b'G' | b'S')
}

/// Builds a map from inline rows. `file` and `field` name the source for errors.
///
/// ```
/// let map = ksurv::maps::grid::from_rows(&["..".into(), ".@".into()], 4, "p.json", "map.grid").unwrap();
/// assert_eq!(map.graph.num_vertices(), 3);
/// ```
pub fn from_rows(rows: &[String], neighborhood: u8, file: &str, field: &str) -> Result<Map> {
    let height = rows.len();
    let width = rows.first().map_or(0, |r| r.len());
    if height == 0 || width == 0 {
        return Err(Error::input(file, field, "the grid is empty"));
    }
    if width.saturating_mul(height) > MAX_CELLS {
        return Err(Error::input(
            file,
            field,
            format!("{width}x{height} cells exceed the limit of {MAX_CELLS}"),
        ));
    }
    let mut passable = Vec::with_capacity(width * height);
    for (y, row) in rows.iter().enumerate() {
        if row.len() != width {
            return Err(Error::input(
                file,
                format!("{field}[{y}]"),
                format!("row has {} cells, row 0 has {width}", row.len()),
            ));
        }
        passable.extend(row.bytes().map(is_passable));
    }
    build(width, height, &passable, neighborhood, GridFrame::Cells)
}

/// Loads a MovingAI `.map` file (`type octile`, `height H`, `width W`, `map`, then H rows).
///
/// The header is checked against the rows that follow: nothing is allocated from the header's
/// numbers until the file's size can back them.
pub fn load_movingai(path: &Path, neighborhood: u8) -> Result<Map> {
    read_movingai(super::open_path(path)?, neighborhood)
}

/// [`load_movingai`] of an opened file.
pub(crate) fn read_movingai(opened: Opened, neighborhood: u8) -> Result<Map> {
    let label = opened.label.clone();
    let bytes = super::read_opened(opened, MAX_MOVINGAI_BYTES)?;
    parse_movingai(&bytes, neighborhood, &label)
}

/// Largest MovingAI file read, in bytes: two per cell of the largest map ([`MAX_CELLS`], room
/// for the line ends), plus 4 KiB for the header.
pub const MAX_MOVINGAI_BYTES: u64 = (MAX_CELLS as u64) * 2 + 4096;

/// Parses the bytes of a MovingAI `.map` file; `label` names it in errors.
///
/// ```
/// let text = b"type octile\nheight 2\nwidth 3\nmap\n..@\n...\n";
/// let map = ksurv::maps::grid::parse_movingai(text, 4, "t.map").unwrap();
/// assert_eq!(map.graph.num_vertices(), 5);
/// assert!(ksurv::maps::grid::parse_movingai(b"type octile\nheight 2000000000\nwidth 3\nmap\n", 4, "t.map").is_err());
/// ```
pub fn parse_movingai(bytes: &[u8], neighborhood: u8, label: &str) -> Result<Map> {
    let mut lines = bytes
        .split(|&b| b == b'\n')
        .map(|l| l.strip_suffix(b"\r").unwrap_or(l))
        .enumerate();
    let (mut height, mut width) = (None, None);
    let mut saw_map = false;
    for (i, line) in lines.by_ref() {
        let text = std::str::from_utf8(line).map_err(|_| {
            Error::input(label, format!("line {}", i + 1), "header is not UTF-8 text")
        })?;
        let mut words = text.split_whitespace();
        match (words.next(), words.next(), words.next()) {
            (None, _, _) => continue,
            (Some("map"), None, _) => {
                saw_map = true;
                break;
            }
            (Some("type"), Some(_), None) => {}
            (Some(key @ ("height" | "width")), Some(val), None) => {
                let v: usize = val.parse().map_err(|_| {
                    Error::input(
                        label,
                        format!("line {}", i + 1),
                        format!("{key} `{val}` is not a positive integer"),
                    )
                })?;
                if v == 0 {
                    return Err(Error::input(
                        label,
                        format!("line {}", i + 1),
                        format!("{key} is 0: the map is empty"),
                    ));
                }
                if key == "height" {
                    height = Some(v)
                } else {
                    width = Some(v)
                }
            }
            _ => {
                return Err(Error::input(
                    label,
                    format!("line {}", i + 1),
                    format!(
                        "unexpected header line `{}`",
                        crate::error::excerpt(text.trim())
                    ),
                ))
            }
        }
    }
    let (Some(height), Some(width)) = (height, width) else {
        return Err(Error::input(
            label,
            "header",
            "missing `height` or `width` line",
        ));
    };
    if !saw_map {
        return Err(Error::input(label, "header", "missing `map` line"));
    }
    if width.saturating_mul(height) > MAX_CELLS {
        return Err(Error::input(
            label,
            "header",
            format!(
                "{width}x{height} cells exceed the limit of {MAX_CELLS}: too large to be a map"
            ),
        ));
    }
    if width.saturating_mul(height) > bytes.len() {
        return Err(Error::input(
            label,
            "header",
            format!(
                "header says {width}x{height} cells but the file has only {} bytes",
                bytes.len()
            ),
        ));
    }
    let mut passable = Vec::with_capacity(width * height);
    let mut rows = 0;
    for (i, line) in lines {
        if line.is_empty() && rows >= height {
            continue;
        }
        if rows == height {
            return Err(Error::input(
                label,
                format!("line {}", i + 1),
                format!("more rows than the header's height {height}"),
            ));
        }
        if line.len() != width {
            return Err(Error::input(
                label,
                format!("line {}", i + 1),
                format!("row has {} cells, header says width {width}", line.len()),
            ));
        }
        passable.extend(line.iter().map(|&c| is_passable(c)));
        rows += 1;
    }
    if rows != height {
        return Err(Error::input(
            label,
            "map",
            format!("file has {rows} rows, header says height {height}"),
        ));
    }
    build(width, height, &passable, neighborhood, GridFrame::Cells)
}
