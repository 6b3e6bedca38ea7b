//! The bytes the GPU reads: vertex, instance and uniform structs laid out as `shaders/scene.wgsl`
//! declares them (`#[repr(C)]`, `bytemuck::Pod`, sizes asserted at compile time and checked
//! against the shader's own layout in the tests), uploaded with `bytemuck::cast_slice`.

use bytemuck::{Pod, Zeroable};

/// A terrain mesh vertex (`TerrainIn`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct TerrainVertex {
    /// World position, metres (x east, y up, z south).
    pub position: [f32; 3],
    pub normal: [f32; 3],
    /// Where in the cell-colour texture, 0–1.
    pub uv: [f32; 2],
}

/// A vertex of flat coloured geometry: route ribbons, circles, the wind arrow (`FlatIn`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct FlatVertex {
    pub position: [f32; 3],
    /// Linear 0–1 RGBA.
    pub colour: [f32; 4],
}

/// How a billboard is shaded (`BillboardIn.style`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BillboardStyle {
    /// A soft puff.
    Smoke,
    /// A crisp disc with a dark rim.
    Marker,
}

/// One camera-facing quad, drawn instanced (`BillboardIn`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Billboard {
    /// xyz: the centre in world space; w: half the side, metres.
    pub centre_size: [f32; 4],
    pub colour: [f32; 4],
    /// 0 smoke, 1 marker.
    pub style: f32,
}

impl Billboard {
    pub fn new(
        centre: glam::Vec3,
        half_size_m: f32,
        colour: [f32; 4],
        style: BillboardStyle,
    ) -> Self {
        Self {
            centre_size: [centre.x, centre.y, centre.z, half_size_m],
            colour,
            style: match style {
                BillboardStyle::Smoke => 0.0,
                BillboardStyle::Marker => 1.0,
            },
        }
    }
}

/// The per-frame uniforms (`Globals`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Globals {
    pub clip_from_world: [[f32; 4]; 4],
    /// xyz: the camera's right axis in world space (for billboards); w unused.
    pub camera_right: [f32; 4],
    /// xyz: the camera's up axis in world space; w unused.
    pub camera_up: [f32; 4],
    /// x: wall-clock seconds (flicker), y: 1 in the natural palette, z: sun strength, w unused.
    pub params: [f32; 4],
}

const _: () = assert!(size_of::<TerrainVertex>() == 32);
const _: () = assert!(size_of::<FlatVertex>() == 28);
const _: () = assert!(size_of::<Billboard>() == 36);
const _: () = assert!(size_of::<Globals>() == 112);

pub const TERRAIN_ATTRS: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2];
pub const FLAT_ATTRS: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];
pub const BILLBOARD_ATTRS: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32];

/// The vertex buffer layout of `T`'s array with `attributes`, stepping per vertex or instance.
pub fn layout<T>(
    attributes: &'static [wgpu::VertexAttribute],
    step_mode: wgpu::VertexStepMode,
) -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: size_of::<T>() as u64,
        step_mode,
        attributes,
    }
}

/// A filterable 2D texture at `first` and its sampler at `first + 1`, read by fragment shaders
/// (the scene's colour lookup and the blit).
pub(crate) fn sampled_texture_entries(first: u32) -> [wgpu::BindGroupLayoutEntry; 2] {
    [
        wgpu::BindGroupLayoutEntry {
            binding: first,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        },
        wgpu::BindGroupLayoutEntry {
            binding: first + 1,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use wgpu::naga;

    /// The shader's own idea of each struct's size, from its WGSL source.
    fn wgsl_struct_size(module: &naga::Module, name: &str) -> u32 {
        module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .map(|(_, t)| match &t.inner {
                naga::TypeInner::Struct { members, span } => {
                    // Vertex inputs are packed by the buffer layout, not the WGSL struct
                    // rules: add up the sizes of the members read from buffers there.
                    if name == "Globals" {
                        *span
                    } else {
                        members
                            .iter()
                            .filter(|m| matches!(m.binding, Some(naga::Binding::Location { .. })))
                            .map(|m| module.types[m.ty].inner.size(module.to_ctx()))
                            .sum()
                    }
                }
                _ => 0,
            })
            .unwrap_or(0)
    }

    #[test]
    fn structs_match_the_shader() {
        let source = include_str!("../../shaders/scene.wgsl");
        let module = naga::front::wgsl::parse_str(source).expect("scene.wgsl parses");
        assert_eq!(
            wgsl_struct_size(&module, "Globals") as usize,
            size_of::<Globals>()
        );
        assert_eq!(
            wgsl_struct_size(&module, "TerrainIn") as usize,
            size_of::<TerrainVertex>()
        );
        assert_eq!(
            wgsl_struct_size(&module, "FlatIn") as usize,
            size_of::<FlatVertex>()
        );
        assert_eq!(
            wgsl_struct_size(&module, "BillboardIn") as usize,
            size_of::<Billboard>()
        );
        // Each attribute list covers its struct exactly.
        let covered = |attrs: &[wgpu::VertexAttribute]| {
            attrs
                .iter()
                .map(|a| a.offset + a.format.size())
                .max()
                .unwrap_or(0) as usize
        };
        assert_eq!(covered(&TERRAIN_ATTRS), size_of::<TerrainVertex>());
        assert_eq!(covered(&FLAT_ATTRS), size_of::<FlatVertex>());
        assert_eq!(covered(&BILLBOARD_ATTRS), size_of::<Billboard>());
    }
}
