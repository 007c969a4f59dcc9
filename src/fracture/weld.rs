//! Welding: vertices closer than a tolerance share one geometric identity.
//!
//! Loaders split vertices at UV seams, normal creases and primitive borders; the cut and the
//! island search need to know that those copies are one point of the surface. Each vertex gets
//! a representative (`rep[v] ≤ v`, the lowest index of its group); attributes stay per vertex.

use glam::Vec3;

use super::hash::FxHashMap;

/// Grid cells are this many tolerances wide, so most points need one lookup.
const CELL_IN_TOL: f32 = 8.0;

/// `rep[v]`: the first earlier vertex within `tol` (max norm) of `v`, or `v` itself.
pub fn weld(positions: &[Vec3], tol: f32) -> Vec<u32> {
    let h = tol * CELL_IN_TOL;
    let inv_h = 1.0 / h;
    let key = |p: Vec3| {
        let q = (p * inv_h).floor();
        [q.x as i32, q.y as i32, q.z as i32]
    };
    let mut head: FxHashMap<[i32; 3], u32> = FxHashMap::default();
    head.reserve(positions.len());
    let mut next = vec![u32::MAX; positions.len()];
    let mut rep: Vec<u32> = (0..positions.len() as u32).collect();
    for (v, &p) in positions.iter().enumerate() {
        let (lo, hi) = (key(p - Vec3::splat(tol)), key(p + Vec3::splat(tol)));
        let mut found = u32::MAX;
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    let mut k = head.get(&[x, y, z]).copied().unwrap_or(u32::MAX);
                    while k != u32::MAX {
                        let d = (positions[k as usize] - p).abs().max_element();
                        if d <= tol && rep[k as usize] < found {
                            found = rep[k as usize];
                        }
                        k = next[k as usize];
                    }
                }
            }
        }
        if found != u32::MAX {
            rep[v] = found;
        }
        let own = key(p);
        let slot = head.entry(own).or_insert(u32::MAX);
        next[v] = *slot;
        *slot = v as u32;
    }
    rep
}
