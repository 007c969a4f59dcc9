//! The built-in teapot: size, count, watertight seams, normals.

use std::collections::HashMap;

use blastfield::model::teapot::DEFAULT_SEGMENTS;
use blastfield::model::{teapot, teapot_default, Mesh};
use glam::Vec3;

/// Directed edge → number of triangles using it in that direction.
fn directed_edges(m: &Mesh) -> HashMap<(u32, u32), u32> {
    let mut edges = HashMap::new();
    for t in &m.triangles {
        for k in 0..3 {
            *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    edges
}

/// Boundary edges (used by one triangle) chained into loops; returns each loop's vertices.
fn boundary_loops(m: &Mesh) -> Vec<Vec<u32>> {
    let edges = directed_edges(m);
    let mut next: HashMap<u32, u32> = HashMap::new();
    for &(a, b) in edges.keys() {
        if !edges.contains_key(&(b, a)) {
            assert!(
                next.insert(a, b).is_none(),
                "two boundary edges leave vertex {a}"
            );
        }
    }
    let mut loops = Vec::new();
    while let Some(&start) = next.keys().min() {
        let mut ring = vec![start];
        let mut v = next.remove(&start).unwrap();
        while v != start {
            ring.push(v);
            v = next.remove(&v).expect("boundary chain does not close");
        }
        loops.push(ring);
    }
    loops
}

#[test]
fn default_triangle_count_is_close_to_the_papers() {
    let m = teapot_default();
    m.assert_valid();
    let s = DEFAULT_SEGMENTS as usize;
    // 32 patches × s² cells × 2, less the s triangles per patch that collapse at the lid's and
    // the bottom's poles (4 patches each).
    assert_eq!(m.triangles.len(), 64 * s * s - 8 * s);
    assert_eq!(m.triangles.len(), 123_552);
    assert!((m.triangles.len() as f64 - 124_008.0).abs() / 124_008.0 < 0.01);
    for s in [1, 2, 7] {
        assert_eq!(
            teapot(s).triangles.len(),
            64 * (s * s) as usize - 8 * s as usize
        );
    }
}

#[test]
fn bounds_are_a_real_teapot_resting_on_the_floor() {
    let m = teapot_default();
    let b = m.bounds().unwrap();
    // Top of the knob and widest point of the body are patch corners, so exact: data units
    // 3.15 and 2.0 times 0.05 m.
    assert!(
        (b.max.y - 0.1575).abs() < 1e-6 && (b.max.z - 0.1).abs() < 1e-6,
        "{b:?}"
    );
    assert!(b.min.y.abs() < 1e-7, "rests on y = 0: {}", b.min.y);
    let size = b.max - b.min;
    assert!((0.30..0.35).contains(&size.x), "handle to spout {size}");
    assert!((0.14..0.17).contains(&size.y), "height {size}");
    assert!((0.19..0.21).contains(&size.z), "body diameter {size}");
    // Body axis on x = z = 0: symmetric in z.
    assert!((b.min.z + b.max.z).abs() < 1e-6);
}

#[test]
fn patches_meet_without_cracks_and_only_the_real_openings_are_open() {
    for s in [3, 8, DEFAULT_SEGMENTS] {
        let m = teapot(s);
        let edges = directed_edges(&m);
        // Consistent winding across every seam: no edge is used twice in one direction.
        assert!(edges.values().all(|&c| c == 1), "s = {s}");
        let loops = boundary_loops(&m);
        let s = s as usize;
        let mut sizes: Vec<usize> = loops.iter().map(Vec::len).collect();
        sizes.sort_unstable();
        // Six openings: both ends of the handle and of the spout (two patch edges around
        // each), the rim's inner edge and the lid's outer edge (four patch edges each). A crack
        // at any of the 60-odd internal seams would add boundary edges to this count.
        assert_eq!(
            sizes,
            vec![2 * s, 2 * s, 2 * s, 2 * s, 4 * s, 4 * s],
            "s = {s}"
        );
        let total: usize = sizes.iter().sum();
        assert_eq!(total, 16 * s);

        // The two round openings are at the rim's height, r = 1.4 and 1.3 data units (each
        // quarter is a cubic's approximation of a circle, off by up to 0.34 %).
        let top = 2.4 * 0.05;
        let mut radii: Vec<f32> = loops
            .iter()
            .filter(|l| l.len() == 4 * s)
            .map(|l| {
                let p: Vec<Vec3> = l.iter().map(|&i| m.positions[i as usize]).collect();
                assert!(p.iter().all(|q| (q.y - top).abs() < 1e-6));
                let r = p[0].with_y(0.0).length();
                let dev = p
                    .iter()
                    .map(|q| (q.with_y(0.0).length() - r).abs())
                    .fold(0.0, f32::max);
                assert!(dev < 5e-3 * r, "r {r} dev {dev}");
                r
            })
            .collect();
        radii.sort_by(f32::total_cmp);
        assert!((radii[0] - 0.065).abs() < 1e-4 && (radii[1] - 0.070).abs() < 1e-4);
    }
}

#[test]
fn no_degenerate_triangles() {
    let m = teapot_default();
    let b = m.bounds().unwrap();
    let scale = (b.max - b.min).max_element();
    for t in &m.triangles {
        assert!(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
        // The smallest triangles touch the poles: (1/44)² of the patch, far above this floor.
        assert!(m.triangle_area(t) > 1e-10 * scale * scale, "{t:?}");
    }
}

#[test]
fn normals_are_unit_and_agree_with_the_faces() {
    let m = teapot_default();
    assert!(m
        .normals
        .iter()
        .all(|n| n.is_finite() && (n.length() - 1.0).abs() < 1e-5));
    // Every vertex normal lies on the front side of every face around it, except at the one
    // point where the handle's lower end touches the body (both surfaces share the vertex, and
    // its averaged normal sits between them).
    let mut bad_vertices: Vec<u32> = Vec::new();
    for t in &m.triangles {
        let [a, b, c] = t.map(|i| m.positions[i as usize]);
        let face = (b - a).cross(c - a).normalize();
        for &i in t {
            if m.normals[i as usize].dot(face) <= 0.0 && !bad_vertices.contains(&i) {
                bad_vertices.push(i);
            }
        }
    }
    assert!(bad_vertices.len() <= 1, "{bad_vertices:?}");
    for &i in &bad_vertices {
        let p = m.positions[i as usize];
        assert!((p - Vec3::new(-0.1, 0.045, 0.0)).length() < 1e-6, "{p}");
    }
}

#[test]
fn normals_point_outward() {
    let m = teapot_default();
    let (mut body, mut bottom, mut lid, mut sides) = (0, 0, 0, 0);
    for (p, n) in m.positions.iter().zip(&m.normals) {
        let r = p.with_y(0.0).length();
        let rim = (0.066..=0.0755).contains(&r) && p.y >= 0.1195;
        let spout_lip = p.x > 0.13 && p.y > 0.115;
        // Body walls (away from the handle and spout, which lie within |z| ≤ 0.033 m):
        // radially outward.
        if p.z.abs() > 0.04 && (0.01..0.115).contains(&p.y) {
            assert!(n.with_y(0.0).dot(p.with_y(0.0)) > 0.0, "body {p} {n}");
            body += 1;
        }
        if p.y < 0.003 && r < 0.07 {
            assert!(n.y < 0.0, "bottom {p} {n}");
            bottom += 1;
        }
        if p.y > 0.12 && (0.02..0.064).contains(&r) {
            assert!(n.y > 0.0, "lid {p} {n}");
            lid += 1;
        }
        // Everywhere but the rolled lips of the rim and the spout (whose inner faces look back
        // at the opening), a normal
        // that leans strongly sideways leans away from the symmetry plane z = 0: true of the
        // body, the lid, and the handle and spout tubes, which are symmetric about that plane.
        if !rim && !spout_lip && n.z.abs() > 0.5 {
            assert!(n.z * p.z > 0.0, "side {p} {n}");
            sides += 1;
        }
    }
    // Each region is checked on thousands of vertices (of 62,129), so a flipped patch anywhere
    // (handle and spout included, through `sides`) fails.
    assert!(body > 9_000 && bottom > 4_000 && lid > 5_000 && sides > 20_000);
}

#[test]
fn one_material_one_part() {
    let m = teapot(4);
    assert_eq!(m.materials.len(), 1);
    assert_eq!(m.part_count, 1);
    assert!(m.triangle_part.iter().all(|&p| p == 0));
    assert!(m.triangle_material.iter().all(|&p| p == 0));
    assert!(!m.has_uvs && !m.has_colors);
}

#[test]
fn deterministic() {
    assert_eq!(teapot(12), teapot(12));
}

#[test]
#[should_panic(expected = "teapot segments")]
fn zero_segments_is_a_contract_violation() {
    teapot(0);
}
