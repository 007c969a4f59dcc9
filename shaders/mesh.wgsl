// All fragments in one draw. Each vertex carries its fragment index; the vertex shader reads
// that fragment's rigid transform (translation + quaternion) from a float texture, which works
// on WebGPU and on WebGL2 (no storage buffers there).

struct Globals {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    // xyz: unit direction towards the light; w: ambient level.
    light: vec4<f32>,
    // xyz: blast point; w: wave-front radius (cracks show where the front has passed).
    blast: vec4<f32>,
    // x: crack line width (m); y: 1 when the base texture is real; z: ground height; w: ground half size.
    misc: vec4<f32>,
    // rgb: colour of inner and side faces.
    interior: vec4<f32>,
    // xyz: ground centre; w: field-slice extent (half size, m).
    ground: vec4<f32>,
    // x: field-slice colour scale (1 / max speed); y: slice opacity; z: nodes per side of the
    // slice (the texture is larger; the slice fills its top-left corner);
    // w: 1 when the target is not sRGB and the shader must gamma-encode itself.
    slice: vec4<f32>,
    // rgb: the clear colour as displayed (the ground fades into it).
    background: vec4<f32>,
    // xyz: where the flash's light is (the blast point); w: its strength (0: no flash).
    flash: vec4<f32>,
    // x: the flash's reach (m); y: the time (s: the fireballs' turbulence); z: fireballs drawn.
    effects: vec4<f32>,
    // Each fireball (src/sim/effects.rs): xyz its centre, w its radius.
    fireballs: array<vec4<f32>, 8>,
    // Each fireball: x its heat (1 white-hot, 0 cold), y its opacity.
    fire_looks: array<vec4<f32>, 8>,
};

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var transforms: texture_2d<f32>;
// One layer per base-colour image of the model (materials pick theirs by the vertex flags).
@group(0) @binding(2) var base_color: texture_2d_array<f32>;
@group(0) @binding(3) var base_sampler: sampler;
@group(0) @binding(4) var field_slice: texture_2d<f32>;

// The fragment-transform texture: PER_ROW fragments per row, TEXELS_PER_FRAGMENT texels each
// (`FragmentRaw` in src/render/uploads.rs; a test there checks these constants against it).
const PER_ROW: u32 = 256u;
const TEXELS_PER_FRAGMENT: u32 = 4u;
// xyz: translation from the rest pose.
const TEXEL_TRANSLATION: u32 = 0u;
// The rotation quaternion.
const TEXEL_ROTATION: u32 = 1u;
// xyz: current centre; w: 1 while moving.
const TEXEL_CENTRE: u32 = 2u;
// xyz: velocity.
const TEXEL_VELOCITY: u32 = 3u;

fn fragment_texel(fragment: u32, texel: u32) -> vec4<f32> {
    let col = i32((fragment % PER_ROW) * TEXELS_PER_FRAGMENT + texel);
    let row = i32(fragment / PER_ROW);
    return textureLoad(transforms, vec2<i32>(col, row), 0);
}

fn rotate(q: vec4<f32>, v: vec3<f32>) -> vec3<f32> {
    let t = 2.0 * cross(q.xyz, v);
    return v + q.w * t + cross(q.xyz, t);
}

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    @location(4) crack: vec3<f32>,
    @location(5) fragment: u32,
    // bits 0-1: surface kind (0 outer, 1 inner, 2 side); bit 2: textured; bits 8-15: the
    // base-colour layer.
    @location(6) flags: u32,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    @location(4) crack: vec3<f32>,
    @location(5) rest: vec3<f32>,
    @location(6) @interpolate(flat) flags: u32,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    let translation = fragment_texel(v.fragment, TEXEL_TRANSLATION).xyz;
    let rotation = fragment_texel(v.fragment, TEXEL_ROTATION);
    let world = rotate(rotation, v.position) + translation;
    var out: VertexOut;
    out.clip = globals.view_proj * vec4<f32>(world, 1.0);
    // Inner and side faces meet the outer surface exactly at its border: push them back a
    // little in depth (a polygon offset) so that they never show through the intact surface.
    if ((v.flags & 3u) != 0u) {
        out.clip.z += 4e-5 * out.clip.w;
    }
    out.world = world;
    out.normal = rotate(rotation, v.normal);
    out.uv = v.uv;
    out.color = v.color;
    out.crack = v.crack;
    out.rest = v.position;
    out.flags = v.flags;
    return out;
}

fn encode(rgb: vec3<f32>) -> vec3<f32> {
    if (globals.slice.w > 0.5) {
        return pow(max(rgb, vec3<f32>(0.0)), vec3<f32>(1.0 / 2.2));
    }
    return rgb;
}

fn shade(base: vec3<f32>, n_in: vec3<f32>, world: vec3<f32>, front: bool) -> vec3<f32> {
    // Thin shells are seen from both sides: light the side that faces the viewer.
    var n = normalize(n_in);
    if (!front) {
        n = -n;
    }
    let l = globals.light.xyz;
    let view = normalize(globals.eye.xyz - world);
    let diffuse = max(dot(n, l), 0.0);
    // A soft fill from the viewer's side keeps faces turned from the key light readable.
    let fill = 0.35 * max(dot(n, view), 0.0);
    let h = normalize(l + view);
    let spec = pow(max(dot(n, h), 0.0), 48.0) * 0.25;
    let ambient = globals.light.w;
    let lit = base * (ambient + (1.0 - ambient) * (0.8 * diffuse + fill)) + vec3<f32>(spec);
    return lit + base * FLASH_COLOUR * flash_light(n, world);
}

// The flash: warm white, bright enough to wash the model out for a moment.
const FLASH_COLOUR: vec3<f32> = vec3<f32>(2.6, 2.15, 1.5);

// How much of the flash reaches a surface at `world` facing `n`: mostly all round (the light
// comes through the cracks and off the air as well as straight), falling off with distance.
fn flash_light(n: vec3<f32>, world: vec3<f32>) -> f32 {
    let strength = globals.flash.w;
    if (strength <= 0.0) {
        return 0.0;
    }
    let to = globals.flash.xyz - world;
    let d = length(to);
    let facing = max(dot(n, to / max(d, 1e-6)), 0.0);
    let r = d / max(globals.effects.x, 1e-6);
    return strength * (0.45 + 0.55 * facing) / (1.0 + r * r);
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let kind = in.flags & 3u;
    let tex = textureSample(base_color, base_sampler, in.uv, (in.flags >> 8u) & 255u);
    var base = in.color.rgb;
    if ((in.flags & 4u) != 0u) {
        base = base * tex.rgb;
    }
    if (kind != 0u) {
        base = globals.interior.rgb;
    }
    var rgb = shade(base, in.normal, in.world, front);
    // Crack lines: distance to the nearest crack edge of this triangle, drawn once the front
    // has passed the point.
    let d = min(in.crack.x, min(in.crack.y, in.crack.z));
    // Derivatives only in uniform control flow (WGSL uniformity rules).
    let aa = max(fwidth(d), 1e-6);
    let w = globals.misc.x;
    let reached = distance(in.rest, globals.blast.xyz) <= globals.blast.w;
    if (kind == 0u && reached && w > 0.0) {
        let line = 1.0 - smoothstep(w - aa, w + aa, d);
        rgb = mix(rgb, vec3<f32>(0.05, 0.04, 0.03), line * 0.85);
    }
    return vec4<f32>(encode(rgb), 1.0);
}

// ---- Ground plane: a large quad with a soft grid, fading out with distance. ----

struct GroundOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

@vertex
fn vs_ground(@builtin(vertex_index) i: u32) -> GroundOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let c = corners[i] * globals.misc.w;
    let world = vec3<f32>(globals.ground.x + c.x, globals.misc.z, globals.ground.z + c.y);
    var out: GroundOut;
    out.clip = globals.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    return out;
}

@fragment
fn fs_ground(in: GroundOut) -> @location(0) vec4<f32> {
    let size = globals.misc.w;
    let cell = size / 24.0;
    let p = (in.world.xz - globals.ground.xz) / cell;
    let g = abs(fract(p - 0.5) - 0.5) / max(fwidth(p), vec2<f32>(1e-6));
    let line = 1.0 - min(min(g.x, g.y), 1.0);
    let r = length(in.world.xz - globals.ground.xz) / size;
    let fade = 1.0 - smoothstep(0.55, 1.0, r);
    let base = vec3<f32>(0.30, 0.31, 0.33);
    let rgb = shade(mix(base, vec3<f32>(0.42, 0.43, 0.46), line * 0.6), vec3<f32>(0.0, 1.0, 0.0), in.world, true);
    return vec4<f32>(encode(rgb) * fade + globals.background.rgb * (1.0 - fade), 1.0);
}

// ---- Wave front: a translucent sphere around the blast point. ----

const LAT: u32 = 16u;
const LON: u32 = 32u;

@vertex
fn vs_front(@builtin(vertex_index) i: u32) -> GroundOut {
    let quad = i / 6u;
    let corner = i % 6u;
    var du = array<u32, 6>(0u, 1u, 1u, 0u, 1u, 0u);
    var dv = array<u32, 6>(0u, 0u, 1u, 0u, 1u, 1u);
    let u = f32(quad % LON + du[corner]) / f32(LON) * 6.2831853;
    let v = f32(quad / LON + dv[corner]) / f32(LAT) * 3.1415927;
    let dir = vec3<f32>(sin(v) * cos(u), cos(v), sin(v) * sin(u));
    let world = globals.blast.xyz + dir * globals.blast.w;
    var out: GroundOut;
    out.clip = globals.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    return out;
}

@fragment
fn fs_front(in: GroundOut) -> @location(0) vec4<f32> {
    let n = normalize(in.world - globals.blast.xyz);
    let view = normalize(globals.eye.xyz - in.world);
    let rim = 1.0 - abs(dot(n, view));
    let a = 0.08 + 0.35 * rim * rim;
    return vec4<f32>(encode(vec3<f32>(1.0, 0.62, 0.25)) * a, a);
}

// ---- Fireballs: a hot, lumpy ball inside each blast source (src/sim/effects.rs). ----

struct FireOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) @interpolate(flat) ball: u32,
};

@vertex
fn vs_fireball(@builtin(vertex_index) i: u32, @builtin(instance_index) ball: u32) -> FireOut {
    let quad = i / 6u;
    let corner = i % 6u;
    var du = array<u32, 6>(0u, 1u, 1u, 0u, 1u, 0u);
    var dv = array<u32, 6>(0u, 0u, 1u, 0u, 1u, 1u);
    let u = f32(quad % LON + du[corner]) / f32(LON) * 6.2831853;
    let v = f32(quad / LON + dv[corner]) / f32(LAT) * 3.1415927;
    let dir = vec3<f32>(sin(v) * cos(u), cos(v), sin(v) * sin(u));
    let b = globals.fireballs[ball];
    // Boiling lobes that move with time: never a clean sphere.
    let t = globals.effects.y * 14.0 + f32(ball) * 2.3;
    let lobes = 0.13 * sin(dir.x * 5.0 + t) * sin(dir.y * 4.0 - 0.8 * t)
        + 0.09 * sin(dir.z * 7.0 + 1.3 * t + dir.x * 3.0);
    let world = b.xyz + dir * b.w * (1.0 + lobes);
    var out: FireOut;
    out.clip = globals.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    out.normal = dir;
    out.ball = ball;
    return out;
}

// White-hot, yellow, orange, a dull red, then soot, as `h` falls from 1 to 0.
fn fire_colour(h: f32) -> vec3<f32> {
    let soot = vec3<f32>(0.16, 0.07, 0.04);
    let red = vec3<f32>(0.85, 0.22, 0.05);
    let orange = vec3<f32>(1.0, 0.55, 0.12);
    let white = vec3<f32>(1.0, 0.93, 0.75);
    let x = clamp(h, 0.0, 1.0) * 3.0;
    if (x < 1.0) {
        return mix(soot, red, x);
    }
    if (x < 2.0) {
        return mix(red, orange, x - 1.0);
    }
    return mix(orange, white, x - 2.0);
}

@fragment
fn fs_fireball(in: FireOut) -> @location(0) vec4<f32> {
    let look = globals.fire_looks[in.ball];
    let n = normalize(in.normal);
    let view = normalize(globals.eye.xyz - in.world);
    // Seen through more of the ball at its middle: hotter and more opaque there.
    let through = abs(dot(n, view));
    // Hot and cooler cells that churn with time.
    let t = globals.effects.y * 10.0 + f32(in.ball) * 1.7;
    let cells = sin(11.0 * n.x + t) * sin(9.0 * n.y - 1.3 * t) * sin(13.0 * n.z + 0.7 * t);
    let h = look.x * (0.6 + 0.4 * through) * (0.82 + 0.18 * cells);
    let glow = 1.0 + 1.6 * h * h;
    // Soft at the edge: a cloud, not a glass ball.
    let a = look.y * smoothstep(0.0, 0.7, through);
    return vec4<f32>(encode(fire_colour(h) * glow) * a, a);
}

// ---- Smoke and dust: soft billboards facing the camera (src/render/particles.rs). ----

struct ParticleOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) corner: vec2<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_particle(
    @builtin(vertex_index) i: u32,
    @location(0) centre: vec4<f32>,
    @location(1) color: vec4<f32>,
) -> ParticleOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let c = corners[i];
    let to_eye = normalize(globals.eye.xyz - centre.xyz);
    var side = cross(vec3<f32>(0.0, 1.0, 0.0), to_eye);
    if (dot(side, side) < 1e-8) {
        side = vec3<f32>(1.0, 0.0, 0.0);
    }
    let right = normalize(side);
    let up = cross(to_eye, right);
    let world = centre.xyz + (right * c.x + up * c.y) * centre.w;
    var out: ParticleOut;
    out.clip = globals.view_proj * vec4<f32>(world, 1.0);
    out.corner = c;
    out.color = color;
    return out;
}

@fragment
fn fs_particle(in: ParticleOut) -> @location(0) vec4<f32> {
    // A soft round puff: opaque-ish at the middle, nothing at the rim.
    let r2 = dot(in.corner, in.corner);
    let soft = max(1.0 - r2, 0.0);
    let a = in.color.a * soft * soft;
    // Lit by the sky light and the flash like everything else.
    let lit = in.color.rgb * (0.75 + 0.25 * globals.light.w) + in.color.rgb * FLASH_COLOUR * 0.3 * globals.flash.w;
    return vec4<f32>(encode(lit) * a, a);
}

// ---- Field slice: the speed on the horizontal plane through the blast point. ----

fn colormap(t: f32) -> vec3<f32> {
    let x = clamp(t, 0.0, 1.0);
    return clamp(vec3<f32>(1.5 * x, 1.5 * x * x, 0.35 + 0.65 * x * x * x) * vec3<f32>(1.0, 1.0, 1.0)
        + vec3<f32>(0.0, 0.0, 0.25 * (1.0 - x)), vec3<f32>(0.0), vec3<f32>(1.0));
}

@vertex
fn vs_slice(@builtin(vertex_index) i: u32) -> GroundOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let c = corners[i] * globals.ground.w;
    let world = globals.blast.xyz + vec3<f32>(c.x, 0.0, c.y);
    var out: GroundOut;
    out.clip = globals.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    return out;
}

@fragment
fn fs_slice(in: GroundOut) -> @location(0) vec4<f32> {
    let dims = vec2<f32>(globals.slice.z, globals.slice.z);
    let uv = (in.world.xz - globals.blast.xz) / (2.0 * globals.ground.w) + 0.5;
    let texel = clamp(vec2<i32>(uv * dims), vec2<i32>(0), vec2<i32>(dims) - 1);
    let s = textureLoad(field_slice, texel, 0).r * globals.slice.x;
    let a = globals.slice.y * smoothstep(0.0, 0.02, s);
    return vec4<f32>(encode(colormap(s)) * a, a);
}

// ---- Velocity arrows: a line from each moving fragment's centre along its velocity. ----

struct ArrowOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) tip: f32,
};

@vertex
fn vs_arrow(@builtin(vertex_index) i: u32, @builtin(instance_index) fragment: u32) -> ArrowOut {
    let centre = fragment_texel(fragment, TEXEL_CENTRE);
    let velocity = fragment_texel(fragment, TEXEL_VELOCITY).xyz;
    // 0.04 s of flight: 10 m/s draws 0.4 m; still fragments collapse to a point (not drawn).
    let along = f32(i) * 0.04 * centre.w;
    var out: ArrowOut;
    out.clip = globals.view_proj * vec4<f32>(centre.xyz + velocity * along, 1.0);
    out.tip = f32(i);
    return out;
}

@fragment
fn fs_arrow(in: ArrowOut) -> @location(0) vec4<f32> {
    return vec4<f32>(encode(mix(vec3<f32>(0.2, 0.7, 1.0), vec3<f32>(1.0, 0.95, 0.3), in.tip)), 1.0);
}
