# Writes tests/data/gltfpack/sphere.glb, the source of the gltfpack fixtures (see
# tests/model_gltf_compression.rs for the gltfpack command of each): python3 sphere.py sphere.glb
# A UV sphere (radius 0.8 at (1, 2, -0.5), 24 x 12) with normals and texture coordinates, as .glb.
import json, math, struct, sys
nu, nv = 24, 12
pos, nrm, uv, idx = [], [], [], []
for j in range(nv + 1):
    th = math.pi * j / nv
    for i in range(nu + 1):
        ph = 2 * math.pi * i / nu
        n = (math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph))
        nrm.append(n)
        pos.append((1 + 0.8 * n[0], 2 + 0.8 * n[1], -0.5 + 0.8 * n[2]))
        uv.append((i / nu, j / nv))
for j in range(nv):
    for i in range(nu):
        a = j * (nu + 1) + i
        b, c, d = a + 1, a + nu + 2, a + nu + 1
        if j > 0: idx += [a, d, b]
        if j < nv - 1: idx += [b, d, c]
def f32(vs): return b"".join(struct.pack("<%df" % len(v), *v) for v in vs)
P, N, T = f32(pos), f32(nrm), f32(uv)
I = struct.pack("<%dH" % len(idx), *idx)
import zlib
def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
raw = b"".join(b"\0" + b"".join(bytes([200, 40 * y + 30 * x, 40]) for x in range(4)) for y in range(4))
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 4, 4, 8, 2, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
bin_ = P + N + T + I
while len(bin_) % 4: bin_ += b"\0"
img_off = len(bin_)
bin_ += png
while len(bin_) % 4: bin_ += b"\0"
o = [0, len(P), len(P) + len(N), len(P) + len(N) + len(T)]
mn = [min(p[k] for p in pos) for k in range(3)]
mx = [max(p[k] for p in pos) for k in range(3)]
n = len(pos)
doc = {
  "asset": {"version": "2.0"},
  "buffers": [{"byteLength": len(bin_)}],
  "bufferViews": [
    {"buffer": 0, "byteOffset": o[0], "byteLength": len(P), "byteStride": 12, "target": 34962},
    {"buffer": 0, "byteOffset": o[1], "byteLength": len(N), "byteStride": 12, "target": 34962},
    {"buffer": 0, "byteOffset": o[2], "byteLength": len(T), "byteStride": 8, "target": 34962},
    {"buffer": 0, "byteOffset": o[3], "byteLength": len(I), "target": 34963},
    {"buffer": 0, "byteOffset": img_off, "byteLength": len(png)}],
  "images": [{"bufferView": 4, "mimeType": "image/png"}],
  "textures": [{"source": 0}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": mn, "max": mx},
    {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
    {"bufferView": 2, "componentType": 5126, "count": n, "type": "VEC2"},
    {"bufferView": 3, "componentType": 5123, "count": len(idx), "type": "SCALAR"}],
  "materials": [{"name": "plain", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.3, 0.2, 1], "baseColorTexture": {"index": 0}}}],
  "meshes": [{"name": "sphere", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}],
  "nodes": [{"name": "sphere", "mesh": 0, "translation": [0.25, 0, 0]}],
  "scenes": [{"nodes": [0]}], "scene": 0,
}
js = json.dumps(doc, separators=(",", ":")).encode()
while len(js) % 4: js += b" "
out = b"glTF" + struct.pack("<II", 2, 12 + 8 + len(js) + 8 + len(bin_))
out += struct.pack("<I", len(js)) + b"JSON" + js + struct.pack("<I", len(bin_)) + b"BIN\0" + bin_
open(sys.argv[1], "wb").write(out)
