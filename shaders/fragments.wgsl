// The fragments' part of a simulation step on the GPU (src/compute/simulation.rs), the same
// rules as src/sim/simulation.rs and src/sim/fragment.rs (docs/method.md §4), one invocation
// per fragment:
//
//   wake:  before the fields step. A STILL fragment that a blast's front has reached by the
//          end of the step (its distance to the point ≤ the front's radius, blasts in order)
//          turns MOVING at the moment the front crossed it, with that blast's spin. The
//          distances, crossing times and spins are the CPU's, computed once per (fragment,
//          blast) when the simulation is uploaded: they depend on the rest pose only.
//   move:  after the fields step. A MOVING fragment samples every blast's (v, ∇v) at the
//          predicted end of the step (trilinear), turns it into the push, interpolates the
//          push in time, integrates with exact drag (sub-steps where the drag is strong) and
//          gravity, rotates by ω h, and resolves ground contact against its rotated vertices:
//          a slow piece rests only in a pose that stands, and otherwise tips over its nearest
//          support edge (src/sim/support.rs). It tracks what the report reads (highest
//          centre, reach, turn, launch, ground contact). Then every fragment's transform goes to `transforms`, in the layout of the
//          renderer's transform texture (src/render/uploads.rs, `FragmentRaw`).
//
// NaN is never relied on (WGSL lets an implementation assume there is none): "no push yet" is
// a flag, and "finite" is tested on the bits.

const MAX_BLASTS: u32 = 8u;
const STILL: u32 = 0u;
const MOVING: u32 = 1u;
const RESTING: u32 = 2u;

struct Grid {
  origin: vec3<f32>,
  inv_h: f32,
  n: u32,
  offset: u32, // first node of this blast's grid in `fields`
  _pad0: u32,
  _pad1: u32,
}

struct Law {
  gravity: vec3<f32>,
  alpha: f32,
  drag_k: f32,
  push_sum: u32,      // 1: P = α g + s, 0: P = α g s
  ground: u32,        // 1: a ground plane at y = ground_y
  ground_y: f32,
  restitution: f32,
  friction: f32,
  spin_damping: f32,
  rest_speed: f32,
  rest_accel: f32,    // half of |gravity|
  inv_tau: f32,
  count: u32,         // fragments
  blasts: u32,
  max_speed: f32,
  drag_step: f32,     // largest (k/m)|v| dt of one sub-step
  max_substeps: f32,
  support_tol: f32,   // support.rs SUPPORT_TOL: the support's height tolerance ÷ the bound
  stand_angle: f32,   // support.rs STAND_ANGLE: the least toppling angle that stands (rad)
  down: f32,          // gravity's pull towards the ground (≥ 0), which tips a piece over
  launch_after: f32,  // Simulation::launch_after: when a woken piece's launch is taken (s)
  max_hull_edges: u32,
  hull_eps: f32,      // support.rs HULL_EPS: points this close (× the bound) are one
  _pad0: u32,
  _pad1: u32,
  _pad2: u32,
  grids: array<Grid, MAX_BLASTS>,
}

// What changes from step to step (one block per step, at a dynamic offset).
struct Step {
  start: f32,
  end: f32,
  live: u32,          // bit b: blast b has gone off by `end`
  _pad: u32,
  radius: array<vec4<f32>, 2>, // front radius of blast b at `end`: radius[b / 4][b % 4]
}

struct Frag {
  position: vec3<f32>,
  wake_time: f32,
  velocity: vec3<f32>,
  state: u32,
  rotation: vec4<f32>,
  omega: vec3<f32>,
  has_push: u32,      // 0: no push yet (the first step after waking takes the new one)
  push: vec3<f32>,
  _pad: f32,
  launch: vec3<f32>,  // the velocity launch_after after waking (has_launch: taken)
  has_launch: u32,
  peak_y: f32,        // highest centre so far
  turned: f32,        // ∫|ω| dt since waking, tipping included
  reach: f32,         // farthest from the rest centre so far
  grounded: u32,      // touching the ground at the end of the step
}

struct Body {
  rest_centre: vec3<f32>,
  load: f32,          // outer area per unit mass (m²/kg)
  bound: f32,         // largest distance from the rest centre to a vertex
  first: u32,         // the fragment's vertices: points[first .. end]
  end: u32,
  _pad: u32,
}

struct Wake {
  omega: vec3<f32>,
  distance: f32,
  time: f32,
  _pad0: f32,
  _pad1: f32,
  _pad2: f32,
}

struct Transform {
  translation: vec4<f32>,
  rotation: vec4<f32>,
  centre: vec4<f32>,  // w: 1 while moving
  velocity: vec4<f32>,
}

@group(0) @binding(0) var<uniform> law: Law;
@group(0) @binding(1) var<uniform> now: Step;
@group(0) @binding(2) var<storage, read_write> frags: array<Frag>;
@group(0) @binding(3) var<storage, read> bodies: array<Body>;
@group(0) @binding(4) var<storage, read> wakes: array<Wake>; // fragment i, blast b: i·blasts + b
@group(0) @binding(5) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> fields: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> transforms: array<Transform>;

fn finite(x: f32) -> bool {
  return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

fn finite3(v: vec3<f32>) -> bool {
  return finite(v.x) && finite(v.y) && finite(v.z);
}

fn gone_off(b: u32) -> bool {
  return (now.live & (1u << b)) != 0u;
}

@compute @workgroup_size(64, 1, 1)
fn wake(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= law.count || frags[i].state != STILL) {
    return;
  }
  for (var b = 0u; b < law.blasts; b++) {
    let w = wakes[i * law.blasts + b];
    if (gone_off(b) && w.distance <= now.radius[b / 4u][b % 4u]) {
      frags[i].omega = w.omega;
      frags[i].state = MOVING;
      frags[i].wake_time = clamp(w.time, now.start, now.end);
      frags[i].has_push = 0u;
      return;
    }
  }
}

// a + (b − a) t, as the CPU's trilinear sample writes it (WGSL's mix is a (1 − t) + b t).
fn lerp4(a: vec4<f32>, b: vec4<f32>, t: f32) -> vec4<f32> {
  return a + (b - a) * t;
}

// (v, ∇v) of blast b at p: trilinear, zero outside its grid (src/sim/field.rs,
// `sample_trilinear`).
fn sample(b: u32, p: vec3<f32>) -> vec4<f32> {
  let grid = law.grids[b];
  let n = grid.n;
  let gp = (p - grid.origin) * grid.inv_h;
  let top = f32(n - 1u);
  if (!(finite3(gp) && all(gp >= vec3(0.0)) && all(gp <= vec3(top)))) {
    return vec4(0.0);
  }
  let i = min(u32(gp.x), n - 2u);
  let j = min(u32(gp.y), n - 2u);
  let k = min(u32(gp.z), n - 2u);
  let f = gp - vec3<f32>(f32(i), f32(j), f32(k));
  let base = grid.offset + i + n * (j + n * k);
  let nn = n * n;
  let c00 = lerp4(fields[base], fields[base + 1u], f.x);
  let c10 = lerp4(fields[base + n], fields[base + n + 1u], f.x);
  let c01 = lerp4(fields[base + nn], fields[base + nn + 1u], f.x);
  let c11 = lerp4(fields[base + nn + n], fields[base + nn + n + 1u], f.x);
  return lerp4(lerp4(c00, c10, f.y), lerp4(c01, c11, f.y), f.z);
}

fn sample_all(p: vec3<f32>) -> vec4<f32> {
  var s = vec4(0.0);
  for (var b = 0u; b < law.blasts; b++) {
    if (gone_off(b)) {
      s += sample(b, p);
    }
  }
  return s;
}

// The push as an acceleration for a fragment with area per mass `load` (MotionLaw::push_accel).
fn push_accel(load: f32, s: vec4<f32>) -> vec3<f32> {
  let grad = s.yzw;
  var a = vec3(0.0);
  if (law.push_sum == 0u) {
    a = grad * (-law.alpha * s.x * load);
  } else {
    let gl = length(grad);
    if (gl > 0.0) {
      a = -grad * ((law.alpha * gl + s.x) * load / gl);
    }
  }
  return select(vec3(0.0), a, finite3(a));
}

// `v` with its length capped at the largest speed; non-finite becomes zero.
fn clamp_length(v: vec3<f32>) -> vec3<f32> {
  let l2 = dot(v, v);
  if (!finite(l2)) {
    return vec3(0.0);
  }
  if (l2 <= law.max_speed * law.max_speed) {
    return v;
  }
  return v * (law.max_speed / sqrt(l2));
}

// Quadratic drag over t: v / (1 + β|v| t).
fn drag(v: vec3<f32>, beta: f32, t: f32) -> vec3<f32> {
  let s = 1.0 + beta * length(v) * t;
  return select(vec3(0.0), v / s, finite(s));
}

struct Motion {
  x: vec3<f32>,
  v: vec3<f32>,
}

// h seconds of push rising linearly from pa to pb, gravity and drag β (simulation.rs, `translate`).
fn translate(x0: vec3<f32>, v0: vec3<f32>, h: f32, pa: vec3<f32>, pb: vec3<f32>, beta: f32) -> Motion {
  var x = x0;
  var v = v0;
  let gravity = law.gravity;
  let drag_step = beta * length(v) * h;
  if (drag_step <= law.drag_step) {
    let coast = v / (1.0 + drag_step);
    let mid = 1.0 / (1.0 + 0.5 * drag_step);
    x += (v * mid) * h + (h * h) * (pa * (1.0 / 3.0) + pb * (1.0 / 6.0) + 0.5 * gravity);
    v = clamp_length(coast + (h * mid) * (0.5 * (pa + pb) + gravity));
    return Motion(x, v);
  }
  // As the CPU's saturating cast: NaN takes one sub-step, +∞ the most.
  let most = select(1.0, law.max_substeps, drag_step > 0.0);
  let count = select(most, clamp(ceil(drag_step / law.drag_step), 1.0, law.max_substeps), finite(drag_step));
  let n = u32(count);
  let dt = h / count;
  let slope = (pb - pa) / count;
  var a0 = pa;
  for (var q = 0u; q < n; q++) {
    let a1 = a0 + slope;
    v = drag(v, beta, 0.5 * dt);
    x += v * dt + (dt * dt) * (a0 * (1.0 / 3.0) + a1 * (1.0 / 6.0) + 0.5 * gravity);
    v += dt * (0.5 * (a0 + a1) + gravity);
    v = clamp_length(drag(v, beta, 0.5 * dt));
    a0 = a1;
  }
  return Motion(x, v);
}

// Hamilton product a b.
fn quat_mul(a: vec4<f32>, b: vec4<f32>) -> vec4<f32> {
  return vec4(
    a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
    a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
    a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
    a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
  );
}

// q v q⁻¹ for a unit q.
fn rotate(q: vec4<f32>, v: vec3<f32>) -> vec3<f32> {
  let b = q.xyz;
  return v * (q.w * q.w - dot(b, b)) + b * (dot(v, b) * 2.0) + cross(b, v) * (q.w * 2.0);
}

// (sin a, cos a) within a few ulp (Cephes' sinf/cosf: the argument reduced by π/4 in three
// parts, then the polynomials on [−π/4, π/4]). WGSL's own sin and cos are only required to be
// within 2⁻¹¹ absolutely, and the spin applies one rotation per step: their error would add up
// to ~1e-3 rad in 100 steps (measured on llvmpipe), where this one stays near 1e-6.
fn sin_cos(a: f32) -> vec2<f32> {
  let x = abs(a);
  var j = u32(x * 1.27323954473516);
  var y = f32(j);
  if ((j & 1u) == 1u) {
    j += 1u;
    y += 1.0;
  }
  j = j & 7u;
  let r = ((x - y * 0.78515625) - y * 2.4187564849853515625e-4) - y * 3.77489497744594108e-8;
  let z = r * r;
  let ps = ((-1.9515295891e-4 * z + 8.3321608736e-3) * z - 1.6666654611e-1) * z * r + r;
  let pc = ((2.443315711809948e-5 * z - 1.388731625493765e-3) * z + 4.166664568298827e-2) * z * z
    - 0.5 * z + 1.0;
  var sj = j;
  var s_sign = select(1.0, -1.0, a < 0.0);
  if (sj > 3u) {
    s_sign = -s_sign;
    sj -= 4u;
  }
  let s = select(ps, pc, sj == 1u || sj == 2u) * s_sign;
  var cj = j;
  var c_sign = 1.0;
  if (cj > 3u) {
    c_sign = -c_sign;
    cj -= 4u;
  }
  if (cj > 1u) {
    c_sign = -c_sign;
  }
  let c = select(pc, ps, cj == 1u || cj == 2u) * c_sign;
  return vec2(s, c);
}

// exp(w h) q, normalised (Quat::from_scaled_axis(w h) * q).
fn spin(q: vec4<f32>, w: vec3<f32>, h: f32) -> vec4<f32> {
  let axis = w * h;
  let angle = length(axis);
  if (angle == 0.0) {
    return q;
  }
  let sc = sin_cos(0.5 * angle);
  let r = vec4((axis / angle) * sc.x, sc.y);
  let out = quat_mul(r, q);
  return out * (1.0 / length(out));
}

fn lowest_point(body: Body, x: vec3<f32>, q: vec4<f32>) -> f32 {
  var lo = bitcast<f32>(0x7f7fffffu); // the largest f32
  for (var p = body.first; p < body.end; p++) {
    lo = min(lo, rotate(q, points[p].xyz - body.rest_centre).y);
  }
  return lo + x.y;
}

// src/sim/support.rs, loop for loop: the support's convex hull by gift wrapping over the
// fragment's points in their order, the toppling angle, the fall direction and the pivot.
struct Support {
  pivot: vec3<f32>,
  angle: f32,
  fall: vec3<f32>,
  lever: f32,
}

fn turned_point(body: Body, q: vec4<f32>, p: u32) -> vec3<f32> {
  return rotate(q, points[p].xyz - body.rest_centre);
}

fn cross2(a: vec2<f32>, b: vec2<f32>) -> f32 {
  return a.x * b.y - a.y * b.x;
}

fn support_of(body: Body, q: vec4<f32>) -> Support {
  var lowest = bitcast<f32>(0x7f7fffffu);
  for (var i = body.first; i < body.end; i++) {
    lowest = min(lowest, turned_point(body, q, i).y);
  }
  let limit = lowest + law.support_tol * body.bound;
  let eps = law.hull_eps * body.bound;
  let eps2 = eps * eps;
  var start = vec2(0.0);
  var have = false;
  for (var i = body.first; i < body.end; i++) {
    let t = turned_point(body, q, i);
    let c = t.xz;
    if (t.y <= limit && (!have || c.x < start.x || (c.x == start.x && c.y < start.y))) {
      start = c;
      have = true;
    }
  }
  var best_d = bitcast<f32>(0x7f7fffffu);
  var edges = false;
  var best_fall = vec2(0.0);
  var best_at = start;
  var at = start;
  for (var k = 0u; k < law.max_hull_edges; k++) {
    var next = vec2(0.0);
    var found = false;
    for (var j = body.first; j < body.end; j++) {
      let t = turned_point(body, q, j);
      let c = t.xz;
      if (t.y > limit || dot(c - at, c - at) <= eps2) {
        continue;
      }
      if (!found) {
        next = c;
        found = true;
      } else {
        let side = cross2(next - at, c - at) / length(next - at);
        let longer = dot(c - at, c - at) > dot(next - at, next - at);
        if (side < -eps || (side <= eps && longer)) {
          next = c;
        }
      }
    }
    if (!found) {
      break;
    }
    let e = next - at;
    let len = length(e);
    let d = cross2(e, -at) / len;
    if (!edges || d < best_d) {
      edges = true;
      best_d = d;
      best_fall = vec2(e.y, -e.x) / len;
      best_at = at;
    }
    at = next;
    if (dot(at - start, at - start) <= eps2) {
      break;
    }
  }
  if (!edges) {
    let off = -start;
    let l = length(off);
    best_d = -l;
    best_fall = select(vec2(1.0, 0.0), off / l, l > 0.0);
    best_at = start;
  }
  let height = -lowest;
  return Support(
    vec3(best_at.x, -height, best_at.y),
    atan2(best_d, max(height, 0.0)),
    vec3(best_fall.x, 0.0, best_fall.y),
    max(sqrt(best_d * best_d + height * height), 1e-9),
  );
}

// Support::landing: the angle about the pivot edge at which another point lands; negative
// when none would (no infinity: WGSL may assume there is none).
fn landing(body: Body, q: vec4<f32>, s: Support) -> f32 {
  let tol = law.support_tol * body.bound;
  var first = -1.0;
  for (var p = body.first; p < body.end; p++) {
    let r = turned_point(body, q, p) - s.pivot;
    if (r.y > tol) {
      let a = atan2(r.y, dot(r, s.fall));
      if (first < 0.0 || a < first) {
        first = a;
      }
    }
  }
  return first;
}

// Support::lowers: tipping by `angle` lowers the centre of mass.
fn lowers(s: Support, angle: f32) -> bool {
  let r = -s.pivot;
  let u = dot(r, s.fall);
  let sc = sin_cos(angle);
  return -u * sc.x + r.y * sc.y < r.y * (1.0 - 1e-3);
}

// Contact::resolve's rest test for a slow piece: `angle` < 0 when it comes to rest, else the
// angle it tips by this step, with its new rotation and the move of its centre.
struct Tip {
  q: vec4<f32>,
  dx: vec3<f32>,
  angle: f32,
}

fn tip_or_rest(body: Body, q: vec4<f32>, h: f32) -> Tip {
  let rest = Tip(q, vec3(0.0), -1.0);
  if (law.down <= 0.0) {
    return rest;
  }
  let s = support_of(body, q);
  if (s.angle >= law.stand_angle) {
    return rest;
  }
  let land = landing(body, q, s);
  if (land < 0.0 || (s.angle > 0.0 && !lowers(s, land))) {
    return rest;
  }
  let angle = min(sqrt(law.down / s.lever) * h, land);
  let sc = sin_cos(0.5 * angle);
  let r = vec4(cross(vec3(0.0, 1.0, 0.0), s.fall) * sc.x, sc.y);
  let out = quat_mul(r, q);
  return Tip(out * (1.0 / length(out)), s.pivot - rotate(r, s.pivot), angle);
}

fn publish(i: u32, f: Frag, centre: vec3<f32>) {
  let moving = select(0.0, 1.0, f.state == MOVING);
  transforms[i] = Transform(
    vec4(f.position - rotate(f.rotation, centre), 0.0),
    f.rotation,
    vec4(f.position, moving),
    vec4(f.velocity, 0.0),
  );
}

@compute @workgroup_size(64, 1, 1)
fn move_fragments(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= law.count) {
    return;
  }
  var f = frags[i];
  let body = bodies[i];
  if (f.state != MOVING) {
    publish(i, f, body.rest_centre);
    return;
  }
  let start = now.start;
  let time = now.end;
  let begin = max(f.wake_time, start);
  let h = time - begin;
  let guess = select(vec3(0.0), f.push, f.has_push != 0u);
  let predicted = f.position + f.velocity * h + (0.5 * h * h) * (guess + law.gravity);
  let p1 = push_accel(body.load, sample_all(predicted));
  let p0 = select(p1, f.push, f.has_push != 0u);
  // Vec3::lerp is a (1 − t) + b t, as mix.
  let pa = mix(p0, p1, clamp((begin - start) * law.inv_tau, 0.0, 1.0));
  let m = translate(f.position, f.velocity, h, pa, p1, law.drag_k * body.load);
  var x = m.x;
  var v = m.v;
  f.push = p1;
  f.has_push = 1u;
  var w = f.omega;
  var q = f.rotation;
  if (any(w != vec3(0.0))) {
    q = spin(q, w, h);
  }
  f.turned += length(w) * h;
  var touched = false;
  if (law.ground != 0u && x.y - body.bound < law.ground_y) {
    let lowest = lowest_point(body, x, q);
    if (lowest < law.ground_y) {
      x.y += law.ground_y - lowest;
      touched = true;
      // Contact::resolve: bounce, Coulomb friction, spin decay, rest or tip.
      let vn = min(v.y, 0.0);
      v.y -= (1.0 + law.restitution) * vn;
      let vt = vec3(v.x, 0.0, v.z);
      let vt_len = length(vt);
      let dv = min(law.friction * (1.0 + law.restitution) * -vn, vt_len);
      if (vt_len > 0.0) {
        v -= vt * (dv / vt_len);
      }
      w *= exp(-law.spin_damping * h);
      if (length(v) < law.rest_speed && length(p1) < law.rest_accel) {
        v = vec3(0.0);
        w = vec3(0.0);
        let tip = tip_or_rest(body, q, h);
        if (tip.angle < 0.0) {
          f.state = RESTING;
        } else {
          q = tip.q;
          x += tip.dx;
          f.turned += tip.angle;
        }
      }
    }
  }
  if (f.has_launch == 0u && time >= f.wake_time + law.launch_after) {
    f.launch = v;
    f.has_launch = 1u;
  }
  f.grounded = u32(touched);
  f.peak_y = max(f.peak_y, x.y);
  f.reach = max(f.reach, length(x - body.rest_centre));
  f.position = x;
  f.velocity = v;
  f.rotation = q;
  f.omega = w;
  frags[i] = f;
  publish(i, f, body.rest_centre);
}

// ---- Smoke and dust (src/compute/particles.rs), after `move_fragments` in each step: the
// law of src/sim/particles.rs, one invocation per slot of the particle ring. A slot holds a
// particle, waits `wait` more steps before its first (it was born later in this batch of
// steps), or is EMPTY. Each writes its billboard (src/render/particles.rs, `ParticleRaw`):
// an empty or waiting slot a zero one, which draws nothing.

const SMOKE: u32 = 0u;
const DUST: u32 = 1u;
const EMPTY: u32 = 2u;

struct ParticleLaw {
  gravity: vec3<f32>,
  air_share: f32,
  smoke_tau: f32,
  dust_tau: f32,
  smoke_keep: f32,    // e^(−τ_step/τ_smoke), as the CPU computes it
  dust_keep: f32,
  buoyancy: f32,
  cooling: f32,       // −3 / life: the heat is e^(cooling · age)
  life: f32,
  dt: f32,
  ground: u32,
  ground_y: f32,
  growth: f32,
  capacity: u32,
  fade_in: f32,
  ember_share: f32,
  max_opacity: f32,
  _pad: f32,
  smoke_rgb: vec4<f32>,
  dust_rgb: vec4<f32>,
  ember_rgb: vec4<f32>,
  points: array<vec4<f32>, MAX_BLASTS>, // blast b's point
}

struct Particle {
  position: vec3<f32>,
  age: f32,
  velocity: vec3<f32>,
  size: f32,
  kind: u32,
  wait: u32,
  _pad0: u32,
  _pad1: u32,
}

struct ParticleRow {
  centre: vec4<f32>,  // w: half width
  color: vec4<f32>,   // a: opacity
}

@group(1) @binding(0) var<uniform> plaw: ParticleLaw;
@group(1) @binding(1) var<storage, read_write> particles: array<Particle>;
@group(1) @binding(2) var<storage, read_write> particle_rows: array<ParticleRow>;

// The air's velocity at p: each blast gone off moves it radially from its point at its
// field's speed (src/sim/particles.rs, `air_velocity`).
fn air_velocity(p: vec3<f32>) -> vec3<f32> {
  var w = vec3(0.0);
  for (var b = 0u; b < law.blasts; b++) {
    if (!gone_off(b)) {
      continue;
    }
    let speed = max(sample(b, p).x, 0.0);
    let r = p - plaw.points[b].xyz;
    let len = length(r);
    if (len > 1e-9 && speed > 0.0) {
      w += r * (speed / len);
    }
  }
  return w;
}

@compute @workgroup_size(64, 1, 1)
fn step_particles(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= plaw.capacity) {
    return;
  }
  var q = particles[i];
  let none = ParticleRow(vec4(0.0), vec4(0.0));
  if (q.kind >= EMPTY) {
    particle_rows[i] = none;
    return;
  }
  if (q.wait > 0u) {
    q.wait -= 1u;
    particles[i] = q;
    particle_rows[i] = none;
    return;
  }
  var tau = plaw.dust_tau;
  var keep = plaw.dust_keep;
  var pull = plaw.gravity;
  if (q.kind == SMOKE) {
    tau = plaw.smoke_tau;
    keep = plaw.smoke_keep;
    pull = vec3(0.0, plaw.buoyancy * exp(plaw.cooling * q.age), 0.0);
  }
  // Relaxes exactly toward the air's velocity plus what the pull gives against the drag.
  let target_v = air_velocity(q.position) * plaw.air_share + pull * tau;
  var v = target_v + (q.velocity - target_v) * keep;
  var p = q.position + target_v * plaw.dt + (q.velocity - target_v) * (tau * (1.0 - keep));
  if (plaw.ground == 1u && p.y < plaw.ground_y) {
    p.y = plaw.ground_y;
    v = vec3(0.0);
  }
  q.position = p;
  q.velocity = v;
  q.age += plaw.dt;
  if (!(q.age < plaw.life) || !finite3(p) || !finite3(v)) {
    q.kind = EMPTY;
    particles[i] = q;
    particle_rows[i] = none;
    return;
  }
  particles[i] = q;
  // Its look (Particles::look, Smoke::rows): it grows as it spreads, fades in and out, and
  // smoke glows like the fireball while young.
  let x = clamp(q.age / max(plaw.life, 1e-6), 0.0, 1.0);
  let size = q.size * (1.0 + plaw.growth * x);
  let opacity = min(x / plaw.fade_in, 1.0) * (1.0 - x) * (1.0 - x);
  var rgb = plaw.dust_rgb.xyz;
  if (q.kind == SMOKE) {
    let young = clamp(1.0 - q.age / (plaw.ember_share * max(plaw.life, 1e-6)), 0.0, 1.0);
    rgb = plaw.smoke_rgb.xyz + (plaw.ember_rgb.xyz - plaw.smoke_rgb.xyz) * young;
  }
  particle_rows[i] = ParticleRow(vec4(p, size), vec4(rgb, opacity * plaw.max_opacity));
}
