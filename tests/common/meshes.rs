//! Meshes the fracture tests and benchmarks build themselves (shared through `#[path]`).
#![allow(dead_code)]

use std::f32::consts::{PI, TAU};

use blastfield::model::{Material, Mesh};
use glam::{Vec2, Vec3, Vec4};

/// A mesh from positions and triangles: computed normals, planar UVs, white, one material.
pub fn mesh(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Mesh {
    let n = positions.len();
    let mut m = Mesh {
        uvs: positions.iter().map(|p| Vec2::new(p.x, p.z)).collect(),
        colors: vec![Vec4::ONE; n],
        triangle_material: vec![0; triangles.len()],
        triangle_part: vec![0; triangles.len()],
        materials: vec![Material::default()],
        part_count: 1,
        positions,
        triangles,
        ..Mesh::default()
    };
    m.compute_normals();
    m
}

/// Signed volume (positive when the closed mesh's triangles wind outward).
fn signed_volume(m: &Mesh) -> f32 {
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// Makes a closed mesh wind outward.
fn orient_outward(mut m: Mesh) -> Mesh {
    if signed_volume(&m) < 0.0 {
        for t in &mut m.triangles {
            t.swap(1, 2);
        }
        m.compute_normals();
    }
    m
}

/// Closed UV sphere with `2 · slices · (stacks − 1)` triangles.
pub fn uv_sphere(stacks: u32, slices: u32, r: f32) -> Mesh {
    let mut p = vec![Vec3::new(0.0, r, 0.0)];
    for i in 1..stacks {
        let th = PI * i as f32 / stacks as f32;
        for j in 0..slices {
            let ph = TAU * j as f32 / slices as f32;
            p.push(r * Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()));
        }
    }
    p.push(Vec3::new(0.0, -r, 0.0));
    let south = p.len() as u32 - 1;
    let ring = |i: u32, j: u32| 1 + (i - 1) * slices + j % slices;
    let mut t = Vec::new();
    for j in 0..slices {
        t.push([0, ring(1, j + 1), ring(1, j)]);
        t.push([south, ring(stacks - 1, j), ring(stacks - 1, j + 1)]);
    }
    for i in 1..stacks - 1 {
        for j in 0..slices {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j),
                ring(i + 1, j + 1),
            );
            t.push([a, b, d]);
            t.push([a, d, c]);
        }
    }
    orient_outward(mesh(p, t))
}

/// A unit sphere of about `n` triangles.
pub fn sphere_with_triangles(n: u32) -> Mesh {
    let k = ((n as f32 / 2.0).sqrt()).round() as u32;
    uv_sphere(k + 1, k, 1.0)
}

/// Open cylinder (no caps), radius 0.5, height 2, `rings × segments` quads.
pub fn open_cylinder(rings: u32, segments: u32) -> Mesh {
    let mut p = Vec::new();
    for i in 0..=rings {
        let y = 2.0 * i as f32 / rings as f32 - 1.0;
        for j in 0..segments {
            let a = TAU * j as f32 / segments as f32;
            p.push(Vec3::new(0.5 * a.cos(), y, 0.5 * a.sin()));
        }
    }
    let id = |i: u32, j: u32| i * segments + j % segments;
    let mut t = Vec::new();
    for i in 0..rings {
        for j in 0..segments {
            let (a, b, c, d) = (id(i, j), id(i, j + 1), id(i + 1, j), id(i + 1, j + 1));
            t.push([a, d, b]);
            t.push([a, c, d]);
        }
    }
    mesh(p, t)
}

/// Each triangle into four, midpoints computed per triangle (so neighbours duplicate them:
/// the fracture must weld). Materials and parts follow the parent triangle.
pub fn subdivide(m: &Mesh, levels: u32) -> Mesh {
    let mut p = m.positions.clone();
    let mut t = m.triangles.clone();
    for _ in 0..levels {
        let mut nt = Vec::with_capacity(t.len() * 4);
        for &[a, b, c] in &t {
            let mut mid = |u: u32, v: u32| {
                p.push((p[u as usize] + p[v as usize]) * 0.5);
                p.len() as u32 - 1
            };
            let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
            nt.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        t = nt;
    }
    let mut out = mesh(p, t);
    let scale = 4usize.pow(levels);
    out.triangle_material = (0..out.triangles.len())
        .map(|i| m.triangle_material[i / scale])
        .collect();
    out.triangle_part = (0..out.triangles.len())
        .map(|i| m.triangle_part[i / scale])
        .collect();
    out.materials = m.materials.clone();
    out.part_count = m.part_count;
    out
}

/// Axis-aligned box, 12 triangles, own vertices per face (flat normals), outward winding.
pub fn cuboid(lo: Vec3, hi: Vec3) -> Mesh {
    let c = |i: u32| {
        Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    };
    let faces = [
        [0, 4, 6, 2],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 2, 3, 1],
        [4, 5, 7, 6],
    ];
    let mut p = Vec::new();
    let mut t = Vec::new();
    for f in faces {
        let base = p.len() as u32;
        p.extend(f.map(c));
        t.push([base, base + 1, base + 2]);
        t.push([base, base + 2, base + 3]);
    }
    orient_outward(mesh(p, t))
}

/// Concatenation; parts and materials are offset so each input stays distinct.
pub fn merge(meshes: &[Mesh]) -> Mesh {
    let mut out = Mesh::default();
    for m in meshes {
        let base = out.positions.len() as u32;
        let mbase = out.materials.len() as u32;
        let pbase = out.part_count;
        out.positions.extend(&m.positions);
        out.normals.extend(&m.normals);
        out.uvs.extend(&m.uvs);
        out.colors.extend(&m.colors);
        out.triangles
            .extend(m.triangles.iter().map(|t| t.map(|i| i + base)));
        out.triangle_material
            .extend(m.triangle_material.iter().map(|&i| i + mbase));
        out.triangle_part
            .extend(m.triangle_part.iter().map(|&i| i + pbase));
        out.materials.extend(m.materials.iter().cloned());
        out.part_count += m.part_count.max(1);
    }
    out
}

/// Closed, concave L-shaped prism (three unit squares, height 1) with coarse triangles:
/// many cells per triangle.
pub fn l_box() -> Mesh {
    let l = [
        (0.0, 0.0),
        (2.0, 0.0),
        (2.0, 1.0),
        (1.0, 1.0),
        (1.0, 2.0),
        (0.0, 2.0),
    ];
    let mut p: Vec<Vec3> = l.iter().map(|&(x, z)| Vec3::new(x, 0.0, z)).collect();
    p.extend(l.iter().map(|&(x, z)| Vec3::new(x, 1.0, z)));
    // The inner corner 3 sees the whole L: fan caps from it.
    let mut t = Vec::new();
    for [a, b, c] in [[3, 0, 1], [3, 1, 2], [3, 4, 5], [3, 5, 0]] {
        t.push([a, b, c]);
        t.push([a + 6, c + 6, b + 6]);
    }
    for i in 0..6u32 {
        let j = (i + 1) % 6;
        t.push([i, i + 6, j + 6]);
        t.push([i, j + 6, j]);
    }
    orient_outward(mesh(p, t))
}

/// Non-manifold "book": three quads (n × n cells each) sharing the edge x = z = 0, y ∈ [0, 1].
pub fn book(n: u32) -> Mesh {
    let mut p = Vec::new();
    let mut t = Vec::new();
    for page in 0..3 {
        let dir = Vec3::new((page as f32 * 2.1).cos(), 0.0, (page as f32 * 2.1).sin());
        let base = p.len() as u32;
        for i in 0..=n {
            for j in 0..=n {
                p.push(Vec3::new(0.0, i as f32 / n as f32, 0.0) + dir * (j as f32 / n as f32));
            }
        }
        let id = |i: u32, j: u32| base + i * (n + 1) + j;
        for i in 0..n {
            for j in 0..n {
                t.push([id(i, j), id(i, j + 1), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i + 1, j)]);
            }
        }
    }
    mesh(p, t)
}

/// Two parallel square sheets 1 cm apart (n × n cells each): Euclidean cells reach across.
pub fn close_sheets(n: u32) -> Mesh {
    let sheet = |y: f32| {
        let mut p = Vec::new();
        let mut t = Vec::new();
        for i in 0..=n {
            for j in 0..=n {
                p.push(Vec3::new(i as f32 / n as f32, y, j as f32 / n as f32));
            }
        }
        let id = |i: u32, j: u32| i * (n + 1) + j;
        for i in 0..n {
            for j in 0..n {
                t.push([id(i, j), id(i, j + 1), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i + 1, j)]);
            }
        }
        mesh(p, t)
    };
    merge(&[sheet(0.0), sheet(0.01)])
}
