// GPU raycasting of SAMR kd blocks (thesis 5.5.1–5.5.2), one invocation per pixel.
//
// Per pixel: the ray of camera.rs `Frame::ray`, clipped to the domain (slab test); the kd
// tree of the frame's cut walked front to back (5.5.3, traverse.rs `walk_ray`: at a split
// the half holding the ray's start first, halves the ray does not reach skipped); per block
// the slab segment [t0, t1], joined with the next block's where both are pieces of one patch
// (one upload), marched with the level's step Δ_l = Δ_0·h_l/h_0
// (5.5.2): ⌈(t1−t0)/Δ_l⌉ midpoint steps, all of length Δ_l but the last, which takes the
// rest; the opacity of a step of length Δ is 1 − e^{−κΔ} = 1 − (1 − α_0)^{Δ/u} (eq. 5.2);
// front-to-back compositing I ← I + T·b, T ← T·T_k (eq. 3.12, 3.13) with early ray
// termination (3.4.3). All in f32; coordinates relative to the hierarchy origin.

struct Params {
    eye: vec3<f32>,
    perspective: u32,
    fwd: vec3<f32>,
    half_h: f32,
    right: vec3<f32>,
    aspect: f32,
    up: vec3<f32>,
    stop_alpha: f32,
    dom_lo: vec3<f32>,
    root: u32,
    dom_hi: vec3<f32>,
    width: u32,
    bg: vec4<f32>,
    height: u32,
    tf_n: u32,
    vmin: f32,
    vmax: f32,
    inv_unit: f32,
    step0: f32,
    // bit 0: vertex data (trilinear), bit 1: pre-classification, bit 2: no opacity correction,
    // bit 3: stop points given (`stop_t` holds each pixel's ray end at opaque geometry).
    flags: u32,
    max_alpha: f32,
}

const NONE: u32 = 0xffffffffu;
// Stack of the kd walk; the host checks that the tree's depth fits.
const STACK: u32 = 128u;

struct Block {
    // World box relative to the hierarchy origin, and the level's step Δ_l.
    lo: vec3<f32>,
    step: f32,
    hi: vec3<f32>,
    // First sample of the block's patch in `samples`.
    offset: u32,
    // 1/h_l per axis.
    inv_h: vec3<f32>,
    level: u32,
    // Level index of the patch's lower cell.
    org: vec3<f32>,
    // Which upload of patch samples the block reads: consecutive blocks of one upload are
    // marched as one segment (render/mod.rs `Ctx::pixel`).
    upload: u32,
    // Largest cell offset per axis in the patch (cells − 1).
    last: vec3<u32>,
    // First flag of the upload's macro-cells in `empty` (NONE: no macro-cell is empty).
    skip: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> blocks: array<Block>;
// kd nodes of the cut as traverse.rs `WalkTree` (descended refined nodes replaced by their
// children): x = kind | axis << 2 (kind 0: block y, 1: split with lower y, upper z, plane w
// as f32 bits relative to the origin); NONE = absent.
@group(0) @binding(2) var<storage, read> nodes: array<vec4<u32>>;
@group(0) @binding(3) var<storage, read> samples: array<f32>;
// The user's RGBA table.
@group(0) @binding(4) var<storage, read> tf: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> out_px: array<vec4<f32>>;
// Per pixel the ray parameter where opaque geometry stops the ray (flags bit 3; +inf: none).
@group(0) @binding(6) var<storage, read> stop_t: array<f32>;
// Per macro-cell of 8³ cells of an upload (x fastest): 1 where no sample can be visible under
// the frame's transfer function (empty-space skipping, render/skip.rs).
@group(0) @binding(7) var<storage, read> empty: array<u32>;

const MACRO: u32 = 8u;
// How far inside a macro-cell's faces skipped samples stay, in cells (skip.rs `INSET`).
const INSET: f32 = 0.01;

fn is_finite(v: f32) -> bool {
    return (bitcast<u32>(v) & 0x7f800000u) != 0x7f800000u;
}

// Ray parameters inside [lo, hi]; empty when x ≥ y. Axes the ray runs parallel to only
// test the origin (traverse.rs `slab`).
fn slab(o: vec3<f32>, d: vec3<f32>, lo: vec3<f32>, hi: vec3<f32>) -> vec2<f32> {
    var t0 = -3.0e38;
    var t1 = 3.0e38;
    for (var a = 0u; a < 3u; a++) {
        if (d[a] == 0.0) {
            if (o[a] < lo[a] || o[a] > hi[a]) {
                return vec2<f32>(1.0, 0.0);
            }
            continue;
        }
        let inv = 1.0 / d[a];
        let ta = (lo[a] - o[a]) * inv;
        let tb = (hi[a] - o[a]) * inv;
        t0 = max(t0, min(ta, tb));
        t1 = min(t1, max(ta, tb));
    }
    return vec2<f32>(t0, t1);
}

// Emission η (xyz) and absorption κ (w) per unit length at value v: the transfer
// function's RGBA interpolated linearly (3.4.1), κ = −ln(1 − α_0)/u, η = c·κ (eq. 3.18,
// 5.2). Non-finite values are transparent.
fn classify(v: f32) -> vec4<f32> {
    if (!is_finite(v)) {
        return vec4<f32>(0.0);
    }
    let n = P.tf_n;
    let x = clamp((v - P.vmin) / (P.vmax - P.vmin), 0.0, 1.0) * f32(n - 1u);
    let i = min(u32(floor(x)), n - 1u);
    let j = min(i + 1u, n - 1u);
    let f = x - f32(i);
    let a = tf[i];
    let e = a + f * (tf[j] - a);
    let kappa = -log(1.0 - min(e.w, P.max_alpha)) * P.inv_unit;
    return vec4<f32>(e.xyz * kappa, kappa);
}

// 1 − e^{−τ} for τ ≥ 0 without the cancellation of 1 − exp(−τ) at small τ.
fn one_minus_exp(tau: f32) -> f32 {
    if (tau < 0.03) {
        return tau * (1.0 - tau * (0.5 - tau * (1.0 / 6.0 - tau * (1.0 / 24.0 - tau / 120.0))));
    }
    return 1.0 - exp(-tau);
}

struct Step {
    b: vec3<f32>,
    tr: f32,
}

// A homogeneous segment of length len: T = e^{−κ·len}, b = (η/κ)(1 − T) (eq. 3.9, 3.10).
fn homogeneous(c: vec4<f32>, len: f32) -> Step {
    let tau = c.w * len;
    let om = one_minus_exp(tau);
    var b: vec3<f32>;
    if (tau > 1.0e-6) {
        b = c.xyz * (om / c.w);
    } else {
        b = c.xyz * len;
    }
    return Step(b, 1.0 - om);
}

// Colour and transparency of a full step of length len at v (eq. 5.2: 1 − e^{−κΔ_l}).
fn full_step(v: f32, len: f32) -> Step {
    return homogeneous(classify(v), len);
}

fn cell_of(blk: Block, x: vec3<f32>) -> vec3<u32> {
    // Truncation equals floor after the clamp (sample.rs `Probe::cell`).
    let c = clamp(vec3<i32>(x), vec3<i32>(0), vec3<i32>(blk.last));
    return vec3<u32>(c);
}

// Emission and absorption at lattice position x of the block: nearest cell (cell data) or
// trilinear on the canonical vertex values (5.3); pre-classification blends the corners'
// coefficients instead of the values (3.4.1).
fn coef_at(blk: Block, x: vec3<f32>) -> vec4<f32> {
    if ((P.flags & 3u) != 3u) {
        return classify(value_at(blk, x));
    }
    let c = cell_of(blk, x);
    let t = clamp(x - vec3<f32>(c), vec3<f32>(0.0), vec3<f32>(1.0));
    let sy = blk.last.x + 2u;
    let sz = sy * (blk.last.y + 2u);
    let base = blk.offset + c.x + sy * c.y + sz * c.z;
    let v0 = samples[base];
    let v1 = samples[base + 1u];
    let v2 = samples[base + sy];
    let v3 = samples[base + sy + 1u];
    let v4 = samples[base + sz];
    let v5 = samples[base + sz + 1u];
    let v6 = samples[base + sz + sy];
    let v7 = samples[base + sz + sy + 1u];
    let k0 = mix4(mix4(classify(v0), classify(v1), t.x), mix4(classify(v2), classify(v3), t.x), t.y);
    let k1 = mix4(mix4(classify(v4), classify(v5), t.x), mix4(classify(v6), classify(v7), t.x), t.y);
    return mix4(k0, k1, t.z);
}

// The field value at lattice position x: nearest cell or trilinear on the vertex values.
fn value_at(blk: Block, x: vec3<f32>) -> f32 {
    let c = cell_of(blk, x);
    if ((P.flags & 1u) == 0u) {
        let nx = blk.last.x + 1u;
        let ny = blk.last.y + 1u;
        return samples[blk.offset + c.x + nx * (c.y + ny * c.z)];
    }
    let t = clamp(x - vec3<f32>(c), vec3<f32>(0.0), vec3<f32>(1.0));
    let sy = blk.last.x + 2u;
    let sz = sy * (blk.last.y + 2u);
    let base = blk.offset + c.x + sy * c.y + sz * c.z;
    let c0 = mix1(mix1(samples[base], samples[base + 1u], t.x), mix1(samples[base + sy], samples[base + sy + 1u], t.x), t.y);
    let c1 = mix1(mix1(samples[base + sz], samples[base + sz + 1u], t.x), mix1(samples[base + sz + sy], samples[base + sz + sy + 1u], t.x), t.y);
    return mix1(c0, c1, t.z);
}

fn mix1(a: f32, b: f32, f: f32) -> f32 {
    return a + f * (b - a);
}

fn mix4(a: vec4<f32>, b: vec4<f32>, f: f32) -> vec4<f32> {
    return a + f * (b - a);
}

// Empty-space skipping (skip.rs `PatchSkip::exit`): x = 1 when the sample at lattice
// position p lies in an empty macro-cell (it would composite b = 0, T = 1), and y is the ray
// parameter before which the ray x0 + t·dx stays in that macro-cell (faces moved in by INSET;
// faces on the patch boundary are no exit, positions beyond clamp into the patch), so the
// samples up to there need no test of their own; y = 3e38 without skipping.
fn macro_run(blk: Block, x0: vec3<f32>, dx: vec3<f32>, p: vec3<f32>) -> vec2<f32> {
    if (blk.skip == NONE) {
        return vec2<f32>(0.0, 3.0e38);
    }
    let m = cell_of(blk, p) / MACRO;
    let dims = blk.last / MACRO + vec3<u32>(1u);
    var flag = 0.0;
    if (empty[blk.skip + m.x + dims.x * (m.y + dims.y * m.z)] != 0u) {
        flag = 1.0;
    }
    var te = 3.0e38;
    for (var a = 0u; a < 3u; a++) {
        if (dx[a] > 0.0 && m[a] + 1u < dims[a]) {
            te = min(te, (f32((m[a] + 1u) * MACRO) - INSET - x0[a]) / dx[a]);
        } else if (dx[a] < 0.0 && m[a] > 0u) {
            te = min(te, (f32(m[a] * MACRO) + INSET - x0[a]) / dx[a]);
        }
    }
    return vec2<f32>(flag, te);
}

// Marches the ray o + t·d over [t0, t1] in block `blk` (fixed steps, the last taking the
// rest), compositing into acc and tr; true once the ray is opaque enough to stop.
fn march(blk: Block, o: vec3<f32>, d: vec3<f32>, t0: f32, t1: f32, acc: ptr<function, vec3<f32>>,
         tr: ptr<function, f32>) -> bool {
    let uncorrected = (P.flags & 4u) != 0u;
    // Pre-classification matters for vertex data only (cell data is nearest neighbour).
    let pre = (P.flags & 3u) == 3u;
    let x0 = o * blk.inv_h - blk.org;
    let dx = d * blk.inv_h;
    let step = blk.step;
    // Without the correction every step gets the opacity of a level-0 step (5.5.2).
    var full_len = step;
    if (uncorrected) {
        full_len = P.step0;
    }
    let n = max(u32(ceil((t1 - t0) / step)), 1u);
    let full = n - 1u;
    var i = 0u;
    // Steps before this lie in the visible macro-cell tested last.
    var tested_to = -3.0e38;
    loop {
        if (i >= full) {
            break;
        }
        let t = t0 + (f32(i) + 0.5) * step;
        if (t >= tested_to) {
            let e = macro_run(blk, x0, dx, x0 + dx * t);
            if (e.x != 0.0) {
                // This step and the following ones before e.y composite nothing; the next one
                // is the first at or after it, t0 + (j + ½)·Δ_l ≥ e.y.
                let q = (e.y - t0) / step - 0.5;
                var j = i + 1u;
                if (q >= f32(full)) {
                    j = full;
                } else if (q > f32(j)) {
                    j = u32(ceil(q));
                }
                i = min(j, full);
                continue;
            }
            tested_to = e.y;
        }
        var st: Step;
        if (pre) {
            st = homogeneous(coef_at(blk, x0 + dx * t), full_len);
        } else {
            st = full_step(value_at(blk, x0 + dx * t), full_len);
        }
        *acc += *tr * st.b;
        *tr *= st.tr;
        if (1.0 - *tr >= P.stop_alpha) {
            return true;
        }
        i++;
    }
    // The last step takes the rest r ∈ (0, Δ_l].
    let a = t0 + f32(full) * step;
    let xl = x0 + dx * (0.5 * (a + t1));
    if (macro_run(blk, x0, dx, xl).x != 0.0) {
        return 1.0 - *tr >= P.stop_alpha;
    }
    var st: Step;
    if (uncorrected && !pre) {
        st = full_step(value_at(blk, xl), full_len);
    } else if (uncorrected) {
        st = homogeneous(coef_at(blk, xl), full_len);
    } else {
        st = homogeneous(coef_at(blk, xl), max(t1 - a, 0.0));
    }
    *acc += *tr * st.b;
    *tr *= st.tr;
    return 1.0 - *tr >= P.stop_alpha;
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= P.width || gid.y >= P.height) {
        return;
    }
    // camera.rs `Frame::ray`: through the pixel centre, row 0 at the top.
    let sx = ((f32(gid.x) + 0.5) / f32(P.width) * 2.0 - 1.0) * P.aspect * P.half_h;
    let sy = (1.0 - (f32(gid.y) + 0.5) / f32(P.height) * 2.0) * P.half_h;
    var o: vec3<f32>;
    var d: vec3<f32>;
    if (P.perspective != 0u) {
        o = P.eye;
        d = normalize(P.fwd + P.right * sx + P.up * sy);
    } else {
        o = P.eye + P.right * sx + P.up * sy;
        d = P.fwd;
    }
    let dom = slab(o, d, P.dom_lo, P.dom_hi);
    let ta = max(dom.x, 0.0);
    var tb = dom.y;
    if ((P.flags & 8u) != 0u) {
        tb = min(tb, stop_t[gid.y * P.width + gid.x]);
    }
    var acc = vec3<f32>(0.0);
    var tr = 1.0;
    // The segment not yet marched: its block and [t0, t1].
    var pend = NONE;
    var pend_t = vec2<f32>(0.0);
    if (ta < tb && P.root != NONE) {
        var st_id: array<u32, STACK>;
        var st_t: array<vec2<f32>, STACK>;
        var sp = 1u;
        st_id[0] = P.root;
        st_t[0] = vec2<f32>(ta, tb);
        while (sp > 0u) {
            sp--;
            let id = st_id[sp];
            let tmin = st_t[sp].x;
            let tmax = st_t[sp].y;
            let nd = nodes[id];
            if ((nd.x & 3u) == 1u) {
                let a = nd.x >> 2u;
                let x = bitcast<f32>(nd.w);
                var near = nd.z;
                var far = nd.y;
                if (o[a] < x || (o[a] == x && d[a] <= 0.0)) {
                    near = nd.y;
                    far = nd.z;
                }
                if (d[a] == 0.0) {
                    if (near != NONE && sp < STACK) {
                        st_id[sp] = near;
                        st_t[sp] = vec2<f32>(tmin, tmax);
                        sp++;
                    }
                    continue;
                }
                let ts = (x - o[a]) / d[a];
                if (ts > tmax || ts <= 0.0) {
                    if (near != NONE && sp < STACK) {
                        st_id[sp] = near;
                        st_t[sp] = vec2<f32>(tmin, tmax);
                        sp++;
                    }
                } else if (ts < tmin) {
                    if (far != NONE && sp < STACK) {
                        st_id[sp] = far;
                        st_t[sp] = vec2<f32>(tmin, tmax);
                        sp++;
                    }
                } else {
                    if (far != NONE && sp < STACK) {
                        st_id[sp] = far;
                        st_t[sp] = vec2<f32>(ts, tmax);
                        sp++;
                    }
                    if (near != NONE && sp < STACK) {
                        st_id[sp] = near;
                        st_t[sp] = vec2<f32>(tmin, ts);
                        sp++;
                    }
                }
                continue;
            }
            if (nd.y == NONE) {
                continue;
            }
            let blk = blocks[nd.y];
            let s = slab(o, d, blk.lo, blk.hi);
            let t0 = max(s.x, tmin);
            let t1 = min(s.y, tmax);
            if (!(t0 < t1)) {
                continue;
            }
            if (pend != NONE && blocks[pend].upload == blk.upload) {
                pend_t.y = t1;
                continue;
            }
            if (pend != NONE && march(blocks[pend], o, d, pend_t.x, pend_t.y, &acc, &tr)) {
                pend = NONE;
                break;
            }
            pend = nd.y;
            pend_t = vec2<f32>(t0, t1);
        }
        if (pend != NONE) {
            _ = march(blocks[pend], o, d, pend_t.x, pend_t.y, &acc, &tr);
        }
    }
    let bg = P.bg;
    out_px[gid.y * P.width + gid.x] = vec4<f32>(acc + tr * bg.xyz, 1.0 - tr + tr * bg.w);
}
