//! Occupancy: which pixels of a [`Raster`] are free cells under a map's [`RosYaml`] rules.
//!
//! Samples are scaled to `[0, 1]` by the image's maximum value (PGM `maxval`, 255 or 65535 for
//! PNG). Grey images count as three equal colour channels, and the pixel's *shade* is the mean of
//! its channels, as in `map_server`:
//!
//! * **trinary** (default): shade = mean of R, G, B and, when the image has alpha, the alpha
//!   channel too (map_server averages alpha in, in this mode only). Occupancy
//!   `p = 1 − shade` (`p = shade` when `negate`), so for an 8-bit grey value `v`,
//!   `p = (255 − v) / 255`. The cell is free iff `p < free_thresh` (and not `p > occupied_thresh`).
//! * **scale**: shade = mean of R, G, B; a pixel that is not fully opaque is unknown (as in
//!   `nav2_map_server`); otherwise free iff `p < free_thresh`, as above.
//! * **raw**: the value `v = round(255 · shade)` is written to the occupancy grid as it is
//!   (`negate` is ignored, as in `nav2_map_server`): `0..=100` is an occupancy percentage, larger
//!   values are unknown. ksurv takes a cell as free iff `v ≤ 100` and `v / 100 < free_thresh`.
//!
//! Unknown and occupied cells are blocked.

use super::raster::Raster;
use super::yaml::{Mode, RosYaml};

/// The free cells of an image under the YAML's rules (row-major), as the module documentation
/// says.
///
/// ```
/// use ksurv::maps::ros::{free_mask, parse_yaml, Raster};
/// let yaml = parse_yaml("image: x\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n", "y").unwrap();
/// let img = Raster { width: 3, height: 1, channels: 1, max: 255, samples: vec![254, 205, 0] };
/// assert_eq!(free_mask(&img, &yaml), vec![true, false, false]);
/// let negated = ksurv::maps::ros::RosYaml { negate: true, ..yaml };
/// assert_eq!(free_mask(&img, &negated), vec![false, false, true]);
/// ```
pub fn free_mask(raster: &Raster, yaml: &RosYaml) -> Vec<bool> {
    let ch = raster.channels.max(1);
    let max = f64::from(raster.max.max(1));
    let has_alpha = ch == 2 || ch == 4;
    let colours = if has_alpha { ch - 1 } else { ch };
    raster
        .samples
        .chunks_exact(ch)
        .map(|px| {
            // Grey counts as three equal colour channels, as map_server's image loaders expand it.
            let colour_sum: f64 = if colours == 1 {
                3.0 * f64::from(px[0])
            } else {
                px[..3].iter().map(|&v| f64::from(v)).sum()
            };
            let alpha = has_alpha.then(|| f64::from(px[ch - 1]));
            match yaml.mode {
                Mode::Raw => {
                    let v = (255.0 * colour_sum / (3.0 * max)).round();
                    v <= 100.0 && v / 100.0 < yaml.free_thresh
                }
                Mode::Trinary | Mode::Scale => {
                    let shade = match (yaml.mode, alpha) {
                        (Mode::Trinary, Some(a)) => (colour_sum + a) / (4.0 * max),
                        (Mode::Scale, Some(a)) if a < max => return false,
                        _ => colour_sum / (3.0 * max),
                    };
                    let occ = if yaml.negate { shade } else { 1.0 - shade };
                    occ < yaml.free_thresh && occ <= yaml.occupied_thresh
                }
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maps::ros::parse_yaml;

    fn yaml(mode: &str) -> RosYaml {
        parse_yaml(
            &format!("image: x\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.25\nmode: {mode}\n"),
            "t",
        )
        .unwrap()
    }

    #[test]
    fn modes_and_alpha() {
        // RGBA pixels: opaque white, half-transparent white, opaque black.
        let img = Raster {
            width: 3,
            height: 1,
            channels: 4,
            max: 255,
            samples: vec![255, 255, 255, 255, 255, 255, 255, 128, 0, 0, 0, 255],
        };
        // Trinary averages alpha in: (3*255 + 128)/4 = 223.25 -> occ 0.1245 < 0.25: free.
        assert_eq!(free_mask(&img, &yaml("trinary")), vec![true, true, false]);
        // Scale: non-opaque pixels are unknown.
        assert_eq!(free_mask(&img, &yaml("scale")), vec![true, false, false]);
        // Raw: the value itself is the occupancy percentage: 255 is unknown, 0 is free.
        assert_eq!(free_mask(&img, &yaml("raw")), vec![false, false, true]);
        let grey = Raster {
            width: 4,
            height: 1,
            channels: 1,
            max: 255,
            samples: vec![0, 24, 25, 101],
        };
        // Raw with free_thresh 0.25: 24 % free, 25 % not, 101 unknown.
        assert_eq!(
            free_mask(&grey, &yaml("raw")),
            vec![true, true, false, false]
        );
        let ga = Raster {
            width: 1,
            height: 1,
            channels: 2,
            max: 65535,
            samples: vec![65535, 0],
        };
        // Grey + alpha in trinary: (3*1 + 0)/4 = 0.75 shade -> occ 0.25, not < 0.25.
        assert_eq!(free_mask(&ga, &yaml("trinary")), vec![false]);
    }
}
