//! Robustness: thousands of deterministic corruptions of valid files (bit flips, byte
//! overwrites, truncations, splices, JSON number edits) must each load or fail with an error,
//! never panic. A native stand-in for the cargo-fuzz target `fuzz/fuzz_targets/load_gltf.rs`.

#[path = "common/gltf.rs"]
mod model_support;

use blastfield::model::{load_gltf, NoResources};
use model_support::Builder;
use serde_json::json;

/// xorshift64*: deterministic, no dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// A file using most features: hierarchy, strips, colours, UVs, a texture, sparse data.
fn rich() -> Builder {
    let mut b = Builder::new();
    let p = b.floats(
        &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0],
        3,
    );
    let n = b.floats(&[0.0, 0.0, 1.0].repeat(4), 3);
    let uv = b.floats(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0], 2);
    let c = b.floats(&[1.0; 16], 4);
    let ix = b.indices_u16(&[0, 1, 2, 3]);
    let img = b.view(b"\x89PNG\r\n\x1a\n0123");
    let sp_i = b.view(&[1]);
    let sp_v = b.view(&[0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 128, 63]);
    b.json["accessors"][p]["sparse"] = json!({"count": 1, "indices": {"bufferView": sp_i, "componentType": 5121}, "values": {"bufferView": sp_v}});
    b.json["images"] = json!([{"bufferView": img, "mimeType": "image/png"}]);
    b.json["textures"] = json!([{"source": 0}]);
    b.json["materials"] = json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]);
    let mesh = b.mesh(json!([
        {"attributes": {"POSITION": p, "NORMAL": n, "TEXCOORD_0": uv, "COLOR_0": c}, "indices": ix, "mode": 5, "material": 0},
        {"attributes": {"POSITION": p}, "mode": 6},
    ]));
    let child = b.node(json!({"mesh": mesh, "matrix": [1,0,0,0, 0,1,0,0, 0,0,-1,0, 1,2,3,1]}));
    let parent = b.node(json!({"mesh": mesh, "children": [child], "rotation": [0, 0.6, 0, 0.8], "scale": [1, 2, 3]}));
    b.root(parent);
    b
}

fn mutate(rng: &mut Rng, src: &[u8], other: &[u8]) -> Vec<u8> {
    let mut v = src.to_vec();
    for _ in 0..1 + rng.below(4) {
        match rng.below(6) {
            0 if !v.is_empty() => {
                let i = rng.below(v.len());
                v[i] ^= 1 << rng.below(8);
            }
            1 if !v.is_empty() => {
                let i = rng.below(v.len());
                v[i] = [0, 0xFF, 0x7F, 0x80, b'9', b'-', b'"'][rng.below(7)];
            }
            2 => v.truncate(rng.below(v.len() + 1)),
            3 if !v.is_empty() && !other.is_empty() => {
                let (i, j) = (rng.below(v.len()), rng.below(other.len()));
                let n = rng.below(64).min(other.len() - j);
                v.splice(i..i, other[j..j + n].iter().copied());
            }
            4 if !v.is_empty() => {
                // Overwrite a little-endian u32 (GLB lengths, indices, float data).
                let i = rng.below(v.len().saturating_sub(3).max(1));
                let val = [0u32, 1, 0xFFFF_FFFF, 0x7FFF_FFFF, 0x8000_0000, 3][rng.below(6)];
                for (k, b) in val.to_le_bytes().iter().enumerate() {
                    if let Some(x) = v.get_mut(i + k) {
                        *x = *b;
                    }
                }
            }
            _ => {
                // Replace a JSON number with an extreme one.
                let digits: Vec<usize> = (0..v.len()).filter(|&i| v[i].is_ascii_digit()).collect();
                if !digits.is_empty() {
                    let i = digits[rng.below(digits.len())];
                    let s = ["4294967295", "-1", "1e308", "99999999999", "0", "2.5"][rng.below(6)];
                    v.splice(i..i + 1, s.bytes());
                }
            }
        }
    }
    v
}

#[test]
fn corrupted_files_never_panic() {
    let b = rich();
    let seeds = [b.glb(), b.gltf_embedded(), model_support::grid_glb(3)];
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut ok, mut err) = (0, 0);
    for k in 0..6000 {
        let src = &seeds[k % seeds.len()];
        let other = &seeds[(k + 1) % seeds.len()];
        let bytes = mutate(&mut rng, src, other);
        match load_gltf(&bytes, &NoResources) {
            Ok(m) => {
                m.mesh.assert_valid();
                ok += 1;
            }
            Err(e) => {
                assert!(!e.to_string().is_empty());
                err += 1;
            }
        }
    }
    // Both outcomes must occur, or the mutations are not exercising the loader.
    assert!(ok > 100 && err > 1000, "ok {ok} err {err}");
}

/// gltfpack's quantised and meshopt-compressed files (tests/data/gltfpack), corrupted: the
/// meshopt decoder and the quantised attributes meet damaged streams and headers.
#[test]
fn corrupted_compressed_files_never_panic() {
    let seeds: [&[u8]; 4] = [
        include_bytes!("data/gltfpack/quantized.glb"),
        include_bytes!("data/gltfpack/meshopt.glb"),
        include_bytes!("data/gltfpack/meshopt-float.glb"),
        include_bytes!("data/gltfpack/meshopt-cz.glb"),
    ];
    let mut rng = Rng(0x2545_F491_4F6C_DD1D);
    let (mut ok, mut err) = (0, 0);
    for k in 0..4000 {
        let bytes = mutate(&mut rng, seeds[k % 4], seeds[(k + 1) % 4]);
        match load_gltf(&bytes, &NoResources) {
            Ok(m) => {
                m.mesh.assert_valid();
                ok += 1;
            }
            Err(e) => {
                assert!(!e.to_string().is_empty());
                err += 1;
            }
        }
    }
    println!("compressed mutations: {ok} loaded, {err} refused");
    assert!(ok > 100 && err > 1000, "ok {ok} err {err}");
}

/// Writes the seed corpus for the cargo-fuzz target: `cargo test --release --test
/// model_gltf_mutations -- --ignored`.
#[test]
#[ignore = "writes files; run explicitly to refresh fuzz/corpus/load_gltf"]
fn write_fuzz_seeds() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/load_gltf");
    std::fs::create_dir_all(&dir).unwrap();
    let b = rich();
    std::fs::write(dir.join("rich.glb"), b.glb()).unwrap();
    std::fs::write(dir.join("rich.gltf"), b.gltf_embedded()).unwrap();
    std::fs::write(dir.join("grid.glb"), model_support::grid_glb(2)).unwrap();
    let meshopt = include_bytes!("data/gltfpack/meshopt.glb");
    std::fs::write(dir.join("gltfpack-meshopt.glb"), meshopt).unwrap();
}
