// One Douglas ADI step of the speed field on the GPU (src/compute/field.rs), the same scheme
// as src/sim/field.rs (docs/method.md §2–§3), in delta form with r = a τ / h²:
//
//   rhs:      S = r (δx² + δy² + δz²) vⁿ + τ c          at every interior node
//   solve_x:  (1 − r/2 δx²) Δ*  = S                       one invocation per x-line
//   solve_y:  (1 − r/2 δy²) Δ** = Δ*                      one invocation per y-line
//   solve_z:  (1 − r/2 δz²) Δ   = Δ**, then vⁿ⁺¹ = max(vⁿ + Δ, 0)   one per z-line
//   gradient: (v, ∂v/∂x, ∂v/∂y, ∂v/∂z) at every node (central inside, one-sided on faces)
//
// Each line solve is the Thomas recurrence with the factors the CPU computes once for (r, m)
// (src/sim/tridiag.rs), run serially by one invocation: a grid line has at most a few hundred
// nodes and there are m² independent lines (3 969 at 65³, 16 129 at 129³), enough to fill a
// GPU, so parallel cyclic reduction's extra work (O(m log m) per line) buys nothing here. The
// y- and z-lines are read with neighbouring invocations on neighbouring addresses (coalesced);
// the x-lines are not (each invocation walks its own row).
//
// `d` is zero on the six faces and never written there, so the face nodes keep their values
// (Dirichlet data), as on the CPU.

struct Params {
  n: u32,          // nodes per axis
  r: f32,          // mesh ratio a τ / h²
  tc: f32,         // τ c
  half_r: f32,     // r / 2
  inv_h: f32,      // 1 / h
  half_inv_h: f32, // 0.5 / h
  clamp: u32,      // 1: speeds are clamped at 0
  _pad: u32,
}

@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read_write> v: array<f32>;
@group(0) @binding(2) var<storage, read_write> d: array<f32>;
// The inverted pivots wᵢ (i < m), then the back-substitution factors (r/2) wᵢ (at m + i).
@group(0) @binding(3) var<storage, read> factors: array<f32>;
@group(0) @binding(4) var<storage, read_write> sampled: array<vec4<f32>>;

fn node(i: u32, j: u32, k: u32) -> u32 {
  return (k * p.n + j) * p.n + i;
}

@compute @workgroup_size(8, 8, 1)
fn rhs(@builtin(global_invocation_id) g: vec3<u32>) {
  let m = p.n - 2u;
  if (g.x >= m || g.y >= m || g.z >= m) {
    return;
  }
  let c = node(g.x + 1u, g.y + 1u, g.z + 1u);
  let nn = p.n * p.n;
  let lap = v[c - 1u] + v[c + 1u] + v[c - p.n] + v[c + p.n] + v[c - nn] + v[c + nn] - 6.0 * v[c];
  d[c] = p.r * lap + p.tc;
}

// Forward elimination along the line whose first interior node is `first`, nodes `s` apart:
// d'₀ = d₀ w₀, d'ᵢ = (dᵢ + (r/2) d'ᵢ₋₁) wᵢ. Returns the last value.
fn eliminate(first: u32, s: u32, m: u32) -> f32 {
  var prev = 0.0;
  for (var q = 0u; q < m; q++) {
    let at = first + q * s;
    prev = (d[at] + p.half_r * prev) * factors[q];
    d[at] = prev;
  }
  return prev;
}

// Back-substitution xᵢ = d'ᵢ + (r/2) wᵢ xᵢ₊₁ along the same line, from its last value.
fn substitute(first: u32, s: u32, m: u32, last: f32) {
  var next = last;
  for (var q = m - 1u; q > 0u; q--) {
    let at = first + (q - 1u) * s;
    next = d[at] + factors[m + q - 1u] * next;
    d[at] = next;
  }
}

@compute @workgroup_size(64, 1, 1)
fn solve_x(@builtin(global_invocation_id) g: vec3<u32>) {
  let m = p.n - 2u;
  if (g.x >= m * m) {
    return;
  }
  let first = node(1u, g.x % m + 1u, g.x / m + 1u);
  substitute(first, 1u, m, eliminate(first, 1u, m));
}

@compute @workgroup_size(64, 1, 1)
fn solve_y(@builtin(global_invocation_id) g: vec3<u32>) {
  let m = p.n - 2u;
  if (g.x >= m * m) {
    return;
  }
  let first = node(g.x % m + 1u, 1u, g.x / m + 1u);
  substitute(first, p.n, m, eliminate(first, p.n, m));
}

fn update(at: u32, delta: f32) {
  let next = v[at] + delta;
  v[at] = select(next, max(next, 0.0), p.clamp != 0u);
}

// The z-lines, with vⁿ⁺¹ = vⁿ + Δ fused into the back-substitution.
@compute @workgroup_size(64, 1, 1)
fn solve_z(@builtin(global_invocation_id) g: vec3<u32>) {
  let m = p.n - 2u;
  if (g.x >= m * m) {
    return;
  }
  let s = p.n * p.n;
  let first = node(g.x % m + 1u, g.x / m + 1u, 1u);
  var next = eliminate(first, s, m);
  update(first + (m - 1u) * s, next);
  for (var q = m - 1u; q > 0u; q--) {
    let at = first + (q - 1u) * s;
    next = d[at] + factors[m + q - 1u] * next;
    update(at, next);
  }
}

// One-sided at the ends of a line, central inside; `q` is the node's place on the line.
fn diff(c: u32, q: u32, s: u32) -> f32 {
  if (q == 0u) {
    return (v[c + s] - v[c]) * p.inv_h;
  }
  if (q == p.n - 1u) {
    return (v[c] - v[c - s]) * p.inv_h;
  }
  return (v[c + s] - v[c - s]) * p.half_inv_h;
}

@compute @workgroup_size(8, 8, 1)
fn gradient(@builtin(global_invocation_id) g: vec3<u32>) {
  if (g.x >= p.n || g.y >= p.n || g.z >= p.n) {
    return;
  }
  let c = node(g.x, g.y, g.z);
  sampled[c] = vec4<f32>(v[c], diff(c, g.x, 1u), diff(c, g.y, p.n), diff(c, g.z, p.n * p.n));
}
