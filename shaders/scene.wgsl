// The 3D scene: terrain coloured by a per-cell texture, flat coloured geometry (route ribbon,
// fire circles, wind arrow) and camera-facing billboards (smoke particles, markers).
// World axes: x east, y up, z south, metres.

struct Globals {
    clip_from_world: mat4x4<f32>,
    // xyz: the camera's right and up axes in world space (for billboards).
    camera_right: vec4<f32>,
    camera_up: vec4<f32>,
    // x: seconds (flicker), y: 1 in the natural palette, z: sun strength, w: unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var cell_colours: texture_2d<f32>;
@group(0) @binding(2) var cell_sampler: sampler;

// ---- terrain ----

struct TerrainIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
};

struct TerrainOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) uv: vec2<f32>,
    @location(2) world: vec3<f32>,
};

@vertex
fn terrain_vs(v: TerrainIn) -> TerrainOut {
    var out: TerrainOut;
    out.clip = globals.clip_from_world * vec4<f32>(v.position, 1.0);
    out.normal = v.normal;
    out.uv = v.uv;
    out.world = v.position;
    return out;
}

fn hash2(p: vec2<f32>) -> f32 {
    return fract(sin(dot(p, vec2<f32>(12.9898, 78.233))) * 43758.5453);
}

@fragment
fn terrain_fs(f: TerrainOut) -> @location(0) vec4<f32> {
    let texel = textureSample(cell_colours, cell_sampler, f.uv);
    let sun = normalize(vec3<f32>(-0.5, 0.8, -0.35));
    let lit = 0.55 + 0.45 * max(dot(normalize(f.normal), sun), 0.0);
    var rgb = texel.rgb * mix(1.0, lit, globals.params.z);
    // Alpha below 1 marks a burning cell: it glows and flickers, unlit.
    if (texel.a < 0.9) {
        let dims = vec2<f32>(textureDimensions(cell_colours));
        let cell = floor(f.uv * dims);
        let phase = hash2(cell) * 6.2831;
        let flicker = 0.75 + 0.25 * sin(globals.params.x * 9.0 + phase);
        rgb = texel.rgb * flicker + vec3<f32>(0.15, 0.05, 0.0);
    }
    return vec4<f32>(rgb, 1.0);
}

// ---- flat coloured geometry ----

struct FlatIn {
    @location(0) position: vec3<f32>,
    @location(1) colour: vec4<f32>,
};

struct FlatOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec4<f32>,
};

@vertex
fn flat_vs(v: FlatIn) -> FlatOut {
    var out: FlatOut;
    out.clip = globals.clip_from_world * vec4<f32>(v.position, 1.0);
    out.colour = v.colour;
    return out;
}

@fragment
fn flat_fs(f: FlatOut) -> @location(0) vec4<f32> {
    return f.colour;
}

// ---- billboards: smoke (style 0, soft) and markers (style 1, solid disc with a dark rim) ----

struct BillboardIn {
    @builtin(vertex_index) corner: u32,
    @location(0) centre_size: vec4<f32>,
    @location(1) colour: vec4<f32>,
    @location(2) style: f32,
};

struct BillboardOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) offset: vec2<f32>,
    @location(1) colour: vec4<f32>,
    @location(2) style: f32,
};

@vertex
fn billboard_vs(v: BillboardIn) -> BillboardOut {
    // Two triangles over the unit square, from the vertex index.
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let c = corners[v.corner];
    let half = v.centre_size.w;
    let world = v.centre_size.xyz
        + globals.camera_right.xyz * (c.x * half)
        + globals.camera_up.xyz * (c.y * half);
    var out: BillboardOut;
    out.clip = globals.clip_from_world * vec4<f32>(world, 1.0);
    out.offset = c;
    out.colour = v.colour;
    out.style = v.style;
    return out;
}

@fragment
fn billboard_fs(f: BillboardOut) -> @location(0) vec4<f32> {
    let r2 = dot(f.offset, f.offset);
    if (r2 > 1.0) {
        discard;
    }
    if (f.style > 0.5) {
        // A marker: solid, with a dark rim so it reads on any ground.
        let rim = select(1.0, 0.15, r2 > 0.6);
        return vec4<f32>(f.colour.rgb * rim, 1.0);
    }
    // Smoke: a soft puff, densest at its centre.
    let soft = (1.0 - r2) * (1.0 - r2);
    return vec4<f32>(f.colour.rgb, f.colour.a * soft);
}
