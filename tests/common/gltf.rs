//! A minimal glTF writer for tests and benchmarks: accessors, nodes and meshes as JSON values,
//! one binary buffer, written as `.glb` or `.gltf`.

#![allow(dead_code)]

use base64::Engine as _;
use serde_json::{json, Value};

pub const FLOAT: u32 = 5126;
pub const U8: u32 = 5121;
pub const U16: u32 = 5123;
pub const U32: u32 = 5125;

pub struct Builder {
    pub json: Value,
    pub bin: Vec<u8>,
}

impl Default for Builder {
    fn default() -> Self {
        Self::new()
    }
}

impl Builder {
    pub fn new() -> Self {
        Self {
            json: json!({
                "asset": {"version": "2.0"},
                "accessors": [], "bufferViews": [], "meshes": [], "nodes": [],
                "scenes": [{"nodes": []}], "scene": 0,
            }),
            bin: Vec::new(),
        }
    }

    fn push(&mut self, key: &str, v: Value) -> usize {
        let arr = self.json[key].as_array_mut().expect(key);
        arr.push(v);
        arr.len() - 1
    }

    /// Appends bytes (4-aligned) as a new buffer view of buffer 0.
    pub fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.push(
            "bufferViews",
            json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()}),
        )
    }

    pub fn accessor(&mut self, view: usize, component: u32, count: usize, kind: &str) -> usize {
        self.push(
            "accessors",
            json!({"bufferView": view, "componentType": component, "count": count, "type": kind}),
        )
    }

    /// f32 data of `dims` components (VEC3 gets min/max, as glTF requires for POSITION).
    pub fn floats(&mut self, data: &[f32], dims: usize) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
        let view = self.view(&bytes);
        let kind = ["SCALAR", "VEC2", "VEC3", "VEC4"][dims - 1];
        let a = self.accessor(view, FLOAT, data.len() / dims, kind);
        if dims == 3 && !data.is_empty() {
            let mut lo = [f32::MAX; 3];
            let mut hi = [f32::MIN; 3];
            for c in data.chunks_exact(3) {
                for k in 0..3 {
                    lo[k] = lo[k].min(c[k]);
                    hi[k] = hi[k].max(c[k]);
                }
            }
            if lo.iter().chain(&hi).all(|v| v.is_finite()) {
                self.json["accessors"][a]["min"] = json!(lo);
                self.json["accessors"][a]["max"] = json!(hi);
            }
        }
        a
    }

    pub fn indices_u16(&mut self, data: &[u16]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.accessor(view, U16, data.len(), "SCALAR")
    }

    pub fn indices_u32(&mut self, data: &[u32]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.accessor(view, U32, data.len(), "SCALAR")
    }

    pub fn mesh(&mut self, primitives: Value) -> usize {
        self.push("meshes", json!({ "primitives": primitives }))
    }

    pub fn node(&mut self, node: Value) -> usize {
        self.push("nodes", node)
    }

    /// Adds a node to the default scene's roots.
    pub fn root(&mut self, node: usize) {
        self.json["scenes"][0]["nodes"]
            .as_array_mut()
            .unwrap()
            .push(json!(node));
    }

    /// A one-primitive mesh on a new root node: returns the node.
    pub fn simple(&mut self, positions: &[f32], indices: Option<&[u16]>, mode: u32) -> usize {
        let pos = self.floats(positions, 3);
        let mut prim = json!({"attributes": {"POSITION": pos}, "mode": mode});
        if let Some(ix) = indices {
            prim["indices"] = json!(self.indices_u16(ix));
        }
        let mesh = self.mesh(json!([prim]));
        let node = self.node(json!({ "mesh": mesh }));
        self.root(node);
        node
    }

    /// The document with the binary buffer declared (at `uri`, or the GLB chunk).
    pub fn with_buffer(&self, uri: Option<String>) -> Value {
        let mut j = self.json.clone();
        let mut buffer = json!({"byteLength": self.bin.len()});
        if let Some(uri) = uri {
            buffer["uri"] = json!(uri);
        }
        if !self.bin.is_empty() {
            j["buffers"] = json!([buffer]);
        }
        j
    }

    pub fn glb(&self) -> Vec<u8> {
        glb(
            &serde_json::to_vec(&self.with_buffer(None)).unwrap(),
            &self.bin,
        )
    }

    pub fn gltf_embedded(&self) -> Vec<u8> {
        let b64 = base64::engine::general_purpose::STANDARD.encode(&self.bin);
        let uri = format!("data:application/octet-stream;base64,{b64}");
        serde_json::to_vec_pretty(&self.with_buffer(Some(uri))).unwrap()
    }

    pub fn gltf_external(&self, uri: &str) -> Vec<u8> {
        serde_json::to_vec(&self.with_buffer(Some(uri.to_owned()))).unwrap()
    }
}

/// A `.glb` container around JSON text and a binary chunk (the library's writer).
pub fn glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
    blastfield::model::glb::write(json, &[bin])
}

/// A flat grid in the XZ plane of `n × n` cells (2 n² triangles), facing +Y, with normals.
pub fn grid_glb(n: usize) -> Vec<u8> {
    let side = n + 1;
    let mut pos = Vec::with_capacity(side * side * 3);
    let mut nrm = Vec::with_capacity(side * side * 3);
    for j in 0..side {
        for i in 0..side {
            pos.extend_from_slice(&[i as f32 / n as f32, 0.0, j as f32 / n as f32]);
            nrm.extend_from_slice(&[0.0, 1.0, 0.0]);
        }
    }
    let mut idx = Vec::with_capacity(n * n * 6);
    for j in 0..n {
        for i in 0..n {
            let a = (j * side + i) as u32;
            let (b, c, d) = (a + 1, a + 1 + side as u32, a + side as u32);
            idx.extend_from_slice(&[a, d, c, a, c, b]);
        }
    }
    let mut b = Builder::new();
    let p = b.floats(&pos, 3);
    let nn = b.floats(&nrm, 3);
    let ix = b.indices_u32(&idx);
    let mesh = b.mesh(json!([{"attributes": {"POSITION": p, "NORMAL": nn}, "indices": ix}]));
    let node = b.node(json!({ "mesh": mesh }));
    b.root(node);
    b.glb()
}
