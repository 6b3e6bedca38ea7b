//! The 3D renderer (the only module, with the app's paint callback, that touches `wgpu`).
//!
//! A plain struct over a device: [`Renderer::new`] builds the pipelines for a colour format,
//! [`Renderer::prepare`] uploads what a [`Frame`] of the `World` shows, and [`Renderer::draw`]
//! records it into a render pass that has a colour target of that format and a
//! [`DEPTH_FORMAT`] depth target. The same renderer draws in the app (through an egui paint
//! callback) and offscreen ([`offscreen`]), so the screenshots and the GPU tests see exactly
//! what the app shows.

pub mod camera;
pub mod offscreen;

use std::borrow::Cow;

use glam::Vec3;
use wgpu::util::DeviceExt as _;

use crate::grid::Cell;
use crate::roads::RoadClass;
use crate::sim::World;
use camera::{OrbitCamera, VERTICAL_EXAGGERATION, cell_point};

pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The paper's colours for the route and markers, and ours for fire and smoke (sRGB).
pub const ROUTE_RGB: [u8; 3] = [230, 20, 20];
pub const TRAVELLED_RGB: [u8; 3] = [255, 110, 190];
pub const START_RGB: [u8; 3] = [30, 60, 255];
pub const GOAL_RGB: [u8; 3] = [255, 230, 0];
pub const EVACUEE_RGB: [u8; 3] = [255, 255, 255];
pub const BURNING_RGB: [u8; 3] = [255, 120, 10];
pub const BURNED_RGB: [u8; 3] = [34, 22, 18];
pub const SMOKE_RGB: [u8; 3] = [185, 185, 190];
pub const CIRCLE_RGB: [u8; 3] = [255, 170, 40];
pub const WIND_RGB: [u8; 3] = [90, 200, 255];
pub const SKY_RGB: [u8; 3] = [18, 22, 30];
/// Road colours: the paper's palette (green good, white bad) and a natural one.
pub const PAPER_GOOD_RGB: [u8; 3] = [0, 210, 0];
pub const PAPER_BAD_RGB: [u8; 3] = [240, 240, 240];
pub const PAPER_GROUND_RGB: [u8; 3] = [30, 30, 34];

/// How the ground is coloured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Palette {
    /// The paper's: good road green, bad road white, the rest near-black.
    #[default]
    Paper,
    /// Vegetation and rock by elevation, asphalt and dirt roads.
    Natural,
}

/// What is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layers {
    pub fire: bool,
    pub smoke: bool,
    pub route: bool,
    pub markers: bool,
    pub wind: bool,
    pub shading: bool,
}

impl Default for Layers {
    fn default() -> Self {
        Self {
            fire: true,
            smoke: true,
            route: true,
            markers: true,
            wind: true,
            shading: true,
        }
    }
}

/// One frame's worth of what to show.
pub struct Frame<'a> {
    pub world: &'a World,
    /// Changes whenever the world is rebuilt from another scenario or map, so the renderer
    /// rebuilds the terrain mesh.
    pub scene_id: u64,
    pub camera: OrbitCamera,
    pub size_px: (u32, u32),
    pub palette: Palette,
    pub layers: Layers,
    /// Wall-clock seconds, for the fire's flicker.
    pub clock_s: f32,
    /// Extra markers, e.g. where a click landed before it snapped to a road.
    pub pins: &'a [(Cell, [u8; 3])],
}

/// Errors the renderer reports (no adapter, a failed readback).
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no GPU adapter available ({0}); run `emberpath simulate` for a headless run, or install a Vulkan driver (e.g. mesa-vulkan-drivers)"
    )]
    NoAdapter(String),
    #[error("the GPU device could not be opened: {0}")]
    Device(String),
    #[error("reading the image back from the GPU failed: {0}")]
    Readback(String),
    #[error("image size {0}×{1} is not drawable (each side 1–8192 pixels)")]
    Size(u32, u32),
}

const TERRAIN_ATTRS: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2];
const FLAT_ATTRS: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];
const BILLBOARD_ATTRS: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32];
const TERRAIN_STRIDE: u64 = 8 * 4;
const FLAT_STRIDE: u64 = 7 * 4;
const BILLBOARD_STRIDE: u64 = 9 * 4;
/// Terrain meshes keep at most this many vertices a side (larger maps are sampled).
const MAX_MESH_SIDE: u32 = 512;

/// A vertex or instance buffer that grows when what it must hold outgrows it.
struct GrowingBuffer {
    buffer: wgpu::Buffer,
    capacity: u64,
    label: &'static str,
    /// How many vertices or instances it holds now.
    count: u32,
}

impl GrowingBuffer {
    fn new(device: &wgpu::Device, label: &'static str) -> Self {
        Self {
            buffer: Self::make(device, label, 4096),
            capacity: 4096,
            label,
            count: 0,
        }
    }

    fn make(device: &wgpu::Device, label: &str, size: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, data: &[f32], stride: u64) {
        let bytes = f32_bytes(data);
        let needed = (bytes.len() as u64).max(4);
        if needed > self.capacity {
            self.capacity = needed.next_power_of_two();
            self.buffer = Self::make(device, self.label, self.capacity);
        }
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, &bytes);
        }
        self.count = (bytes.len() as u64 / stride) as u32;
    }
}

fn f32_bytes(data: &[f32]) -> Vec<u8> {
    data.iter().flat_map(|v| v.to_le_bytes()).collect()
}

fn rgba(rgb: [u8; 3], alpha: f32) -> [f32; 4] {
    [
        f32::from(rgb[0]) / 255.0,
        f32::from(rgb[1]) / 255.0,
        f32::from(rgb[2]) / 255.0,
        alpha,
    ]
}

/// The static part of a scene: the terrain mesh and the cell texture's size.
struct SceneGpu {
    id: u64,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    cell_texture: wgpu::Texture,
    bind_group: wgpu::BindGroup,
    /// What the cell texture was last built from: (steps, palette, layers.fire).
    cells_key: Option<(u64, Palette, bool)>,
}

pub struct Renderer {
    terrain_pipeline: wgpu::RenderPipeline,
    flat_pipeline: wgpu::RenderPipeline,
    smoke_pipeline: wgpu::RenderPipeline,
    marker_pipeline: wgpu::RenderPipeline,
    bind_group_layout: wgpu::BindGroupLayout,
    globals: wgpu::Buffer,
    sampler: wgpu::Sampler,
    scene: Option<SceneGpu>,
    flat: GrowingBuffer,
    smoke: GrowingBuffer,
    markers: GrowingBuffer,
    cell_rgba: Vec<u8>,
}

/// A filterable 2D texture at `first` and its sampler at `first + 1`, read by fragment shaders
/// (the scene's colour lookup and the app's blit).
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

impl Renderer {
    pub fn new(device: &wgpu::Device, color_format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("emberpath scene"),
            source: wgpu::ShaderSource::Wgsl(Cow::Borrowed(include_str!(
                "../../shaders/scene.wgsl"
            ))),
        });
        let [texture, sampler] = sampled_texture_entries(1);
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("emberpath globals"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                texture,
                sampler,
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("emberpath scene"),
            bind_group_layouts: &[Some(&bind_group_layout)],
            immediate_size: 0,
        });
        let pipeline = |label: &str,
                        vs: &str,
                        fs: &str,
                        buffer: wgpu::VertexBufferLayout<'_>,
                        depth_write: bool,
                        depth_compare: wgpu::CompareFunction,
                        bias: wgpu::DepthBiasState| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers: &[Some(buffer)],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(depth_compare),
                    stencil: Default::default(),
                    bias,
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: color_format,
                        blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let terrain_layout = wgpu::VertexBufferLayout {
            array_stride: TERRAIN_STRIDE,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &TERRAIN_ATTRS,
        };
        let flat_layout = wgpu::VertexBufferLayout {
            array_stride: FLAT_STRIDE,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &FLAT_ATTRS,
        };
        let billboard_layout = wgpu::VertexBufferLayout {
            array_stride: BILLBOARD_STRIDE,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &BILLBOARD_ATTRS,
        };
        use wgpu::CompareFunction::{Always, LessEqual};
        let terrain_pipeline = pipeline(
            "terrain",
            "terrain_vs",
            "terrain_fs",
            terrain_layout,
            true,
            LessEqual,
            Default::default(),
        );
        let flat_pipeline = pipeline(
            "flat",
            "flat_vs",
            "flat_fs",
            flat_layout,
            true,
            LessEqual,
            // Pulled towards the camera, more on steep slopes, so it wins over the terrain
            // it lies on where the coarser mesh rises between its vertices.
            wgpu::DepthBiasState {
                constant: -64,
                slope_scale: -4.0,
                clamp: 0.0,
            },
        );
        let smoke_pipeline = pipeline(
            "smoke",
            "billboard_vs",
            "billboard_fs",
            billboard_layout.clone(),
            false,
            LessEqual,
            Default::default(),
        );
        // Markers stay visible behind hills: they are where the user asked to go.
        let marker_pipeline = pipeline(
            "markers",
            "billboard_vs",
            "billboard_fs",
            billboard_layout,
            false,
            Always,
            Default::default(),
        );
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("emberpath globals"),
            size: 112,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        // Nearest: each cell keeps its own colour, as crisp as the map it comes from.
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("cells"),
            mag_filter: wgpu::FilterMode::Nearest,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Self {
            terrain_pipeline,
            flat_pipeline,
            smoke_pipeline,
            marker_pipeline,
            bind_group_layout,
            globals,
            sampler,
            scene: None,
            flat: GrowingBuffer::new(device, "flat geometry"),
            smoke: GrowingBuffer::new(device, "smoke billboards"),
            markers: GrowingBuffer::new(device, "marker billboards"),
            cell_rgba: Vec::new(),
        }
    }

    /// The background colour a pass should clear to.
    pub fn clear_color() -> wgpu::Color {
        let [r, g, b] = SKY_RGB;
        wgpu::Color {
            r: f64::from(r) / 255.0,
            g: f64::from(g) / 255.0,
            b: f64::from(b) / 255.0,
            a: 1.0,
        }
    }

    /// Uploads what `frame` shows.
    pub fn prepare(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &Frame<'_>) {
        let world = frame.world;
        let scenario = world.scenario();
        let terrain = &scenario.terrain;
        if self.scene.as_ref().map(|s| s.id) != Some(frame.scene_id) {
            self.scene = Some(self.build_scene(device, frame));
        }
        let Some(scene) = self.scene.as_mut() else {
            return;
        };

        // Cells: road classes, burned and burning ground; rebuilt when the step changes.
        let key = (world.steps(), frame.palette, frame.layers.fire);
        if scene.cells_key != Some(key) {
            fill_cell_colours(&mut self.cell_rgba, world, frame.palette, frame.layers.fire);
            let (w, h) = (scenario.map.width(), scenario.map.height());
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &scene.cell_texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                &self.cell_rgba,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(4 * w),
                    rows_per_image: Some(h),
                },
                wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
            );
            scene.cells_key = Some(key);
        }

        // Globals.
        let (w_px, h_px) = frame.size_px;
        let aspect = w_px as f32 / h_px.max(1) as f32;
        let clip_from_world = frame.camera.clip_from_world(aspect);
        let view_from_world = frame.camera.view_from_world();
        let world_from_view = view_from_world.inverse();
        let right = world_from_view.x_axis.truncate().normalize_or_zero();
        let up = world_from_view.y_axis.truncate().normalize_or_zero();
        let mut g: Vec<f32> = clip_from_world.to_cols_array().to_vec();
        g.extend([right.x, right.y, right.z, 0.0, up.x, up.y, up.z, 0.0]);
        g.extend([
            frame.clock_s,
            if frame.palette == Palette::Natural {
                1.0
            } else {
                0.0
            },
            if frame.layers.shading { 1.0 } else { 0.0 },
            0.0,
        ]);
        queue.write_buffer(&self.globals, 0, &f32_bytes(&g));

        let extent_m = terrain_extent_m(world);
        let cell_m = terrain.cell_size_m() as f32;

        // Flat geometry: route, travelled path, the paper's circles, the wind arrow.
        let mut flat = Vec::new();
        // Just above the ground (a depth bias does the rest), so that the ribbon lies on its
        // road from any angle rather than floating beside it.
        let lift = cell_m * 0.4;
        if frame.layers.route {
            let width = (cell_m * 2.4).max(extent_m / 320.0);
            let travelled = world.travelled();
            push_ribbon(
                &mut flat,
                world,
                &travelled,
                width * 0.6,
                lift * 0.9,
                rgba(TRAVELLED_RGB, 1.0),
            );
            push_ribbon(
                &mut flat,
                world,
                world.route_ahead(),
                width,
                lift,
                rgba(ROUTE_RGB, 1.0),
            );
        }
        if frame.layers.fire {
            for source in world.paper_sources() {
                if source.starts_in_steps > 0 || source.radius_cells <= 0.0 {
                    continue;
                }
                push_circle(
                    &mut flat,
                    world,
                    (source.x as f32 + 0.5) * cell_m,
                    (source.y as f32 + 0.5) * cell_m,
                    source.radius_cells as f32 * cell_m,
                    (cell_m * 1.2).max(extent_m / 600.0),
                    lift,
                    rgba(CIRCLE_RGB, 0.9),
                );
            }
        }
        if frame.layers.wind {
            push_wind_arrow(&mut flat, world, extent_m);
        }
        self.flat.write(device, queue, &flat, FLAT_STRIDE);

        // Smoke billboards, fainter where the concentration is low.
        let mut smoke = Vec::new();
        if frame.layers.smoke
            && let Some(s) = world.smoke()
        {
            let conc = s.concentration();
            let threshold = s.params().block_threshold.max(1e-3);
            let lifetime = s.params().lifetime_s.max(1.0) as f32;
            let base_half = (cell_m * 2.0).max(extent_m / 450.0);
            smoke.reserve(s.particles().len() * 9);
            for p in s.particles() {
                let cx = (p.x_m / cell_m).floor();
                let cy = (p.y_m / cell_m).floor();
                let Some(cell) = (cx >= 0.0 && cy >= 0.0)
                    .then(|| Cell::new(cx as u32, cy as u32))
                    .filter(|c| terrain.elevations().get(*c).is_some())
                else {
                    continue;
                };
                let ground = terrain.elevation_m(cell) as f32 * VERTICAL_EXAGGERATION;
                let density = conc.get(cell).copied().unwrap_or(0.0) / threshold;
                let age = (p.age_s / lifetime).clamp(0.0, 1.0);
                let alpha = (0.06 + 0.3 * density.min(1.0)) * (1.0 - age).sqrt();
                let half = base_half * (1.0 + 1.5 * age);
                let [r, g, b, _] = rgba(SMOKE_RGB, 0.0);
                smoke.extend([
                    p.x_m,
                    ground + p.z_m * VERTICAL_EXAGGERATION + half * 0.5,
                    p.y_m,
                    half,
                    r,
                    g,
                    b,
                    alpha,
                    0.0,
                ]);
            }
        }
        self.smoke.write(device, queue, &smoke, BILLBOARD_STRIDE);

        // Markers: start, goal, the evacuee and any pins.
        let mut markers = Vec::new();
        if frame.layers.markers {
            let half = (cell_m * 3.0).max(extent_m / 110.0);
            let mut marker = |cell: Cell, rgb: [u8; 3], scale: f32| {
                let p = cell_point(terrain, cell);
                let [r, g, b, _] = rgba(rgb, 1.0);
                markers.extend([
                    p.x,
                    p.y + half * scale,
                    p.z,
                    half * scale,
                    r,
                    g,
                    b,
                    1.0,
                    1.0,
                ]);
            };
            for &(cell, rgb) in frame.pins {
                marker(cell, rgb, 0.6);
            }
            marker(scenario.start, START_RGB, 1.0);
            marker(scenario.goal, GOAL_RGB, 1.0);
            // Smaller, so the start still shows round it before the evacuee leaves.
            marker(world.evacuee(), EVACUEE_RGB, 0.5);
        }
        self.markers
            .write(device, queue, &markers, BILLBOARD_STRIDE);
    }

    fn build_scene(&self, device: &wgpu::Device, frame: &Frame<'_>) -> SceneGpu {
        let world = frame.world;
        let terrain = &world.scenario().terrain;
        let (w, h) = (terrain.elevations().width(), terrain.elevations().height());
        let stride = w.max(h).div_ceil(MAX_MESH_SIDE).max(1);
        let axis = |n: u32| {
            let mut v: Vec<u32> = (0..n).step_by(stride as usize).collect();
            if v.last() != Some(&(n - 1)) {
                v.push(n - 1);
            }
            v
        };
        let (xs, ys) = (axis(w), axis(h));
        let mut vertices = Vec::with_capacity(xs.len() * ys.len() * 8);
        for &y in &ys {
            for &x in &xs {
                let cell = Cell::new(x, y);
                let p = cell_point(terrain, cell);
                let (gx, gy) = terrain.gradient(cell);
                let n = Vec3::new(
                    -gx as f32 * VERTICAL_EXAGGERATION,
                    1.0,
                    -gy as f32 * VERTICAL_EXAGGERATION,
                )
                .normalize_or_zero();
                vertices.extend([
                    p.x,
                    p.y,
                    p.z,
                    n.x,
                    n.y,
                    n.z,
                    (x as f32 + 0.5) / w as f32,
                    (y as f32 + 0.5) / h as f32,
                ]);
            }
        }
        let cols = xs.len() as u32;
        let mut indices: Vec<u32> = Vec::new();
        for r in 0..ys.len().saturating_sub(1) as u32 {
            for c in 0..cols.saturating_sub(1) {
                let i = r * cols + c;
                indices.extend([i, i + cols, i + 1, i + 1, i + cols, i + cols + 1]);
            }
        }
        let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("terrain vertices"),
            contents: &f32_bytes(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let index_bytes: Vec<u8> = indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("terrain indices"),
            contents: &index_bytes,
            usage: wgpu::BufferUsages::INDEX,
        });
        let cell_texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("cell colours"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = cell_texture.create_view(&wgpu::TextureViewDescriptor::default());
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("emberpath scene"),
            layout: &self.bind_group_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.globals.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        });
        SceneGpu {
            id: frame.scene_id,
            vertices: vertex_buffer,
            indices: index_buffer,
            index_count: indices.len() as u32,
            cell_texture,
            bind_group,
            cells_key: None,
        }
    }

    /// Records the prepared frame into `pass` (colour of the renderer's format, depth
    /// [`DEPTH_FORMAT`]).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        let Some(scene) = &self.scene else {
            return;
        };
        pass.set_bind_group(0, &scene.bind_group, &[]);
        pass.set_pipeline(&self.terrain_pipeline);
        pass.set_vertex_buffer(0, scene.vertices.slice(..));
        pass.set_index_buffer(scene.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..scene.index_count, 0, 0..1);
        if self.flat.count > 0 {
            pass.set_pipeline(&self.flat_pipeline);
            pass.set_vertex_buffer(0, self.flat.buffer.slice(..));
            pass.draw(0..self.flat.count, 0..1);
        }
        if self.smoke.count > 0 {
            pass.set_pipeline(&self.smoke_pipeline);
            pass.set_vertex_buffer(0, self.smoke.buffer.slice(..));
            pass.draw(0..6, 0..self.smoke.count);
        }
        if self.markers.count > 0 {
            pass.set_pipeline(&self.marker_pipeline);
            pass.set_vertex_buffer(0, self.markers.buffer.slice(..));
            pass.draw(0..6, 0..self.markers.count);
        }
    }

    /// Smoke billboards uploaded by the last `prepare`.
    pub fn smoke_count(&self) -> u32 {
        self.smoke.count
    }
}

/// Width or height of the terrain, whichever is larger, metres.
fn terrain_extent_m(world: &World) -> f32 {
    let t = &world.scenario().terrain;
    let s = t.cell_size_m() as f32;
    t.elevations().width().max(t.elevations().height()) as f32 * s
}

/// How long a cell that caught fire still shows as burning.
fn burning_window_s(world: &World) -> f64 {
    (world.scenario().file.run.step_s * 2.0).max(120.0)
}

/// The colour of every cell into `out` (RGBA, row-major); alpha 128 marks a burning cell.
fn fill_cell_colours(out: &mut Vec<u8>, world: &World, palette: Palette, fire: bool) {
    let scenario = world.scenario();
    let classes = scenario.map.classes();
    let terrain = scenario.terrain.elevations();
    let now = world.time_s();
    let window = burning_window_s(world);
    let burn = world.burn_time_s();
    let (lo, hi) = terrain
        .as_slice()
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &z| {
            (a.min(z), b.max(z))
        });
    let span = (hi - lo).max(1.0);
    out.clear();
    out.reserve(classes.as_slice().len() * 4);
    for (i, class) in classes.as_slice().iter().enumerate() {
        let burned_at = burn.as_slice().get(i).copied().unwrap_or(f64::INFINITY);
        let (rgb, alpha) = if fire && burned_at <= now {
            if now - burned_at <= window {
                (BURNING_RGB, 128)
            } else {
                (BURNED_RGB, 255)
            }
        } else {
            let rgb = match (palette, class) {
                (Palette::Paper, RoadClass::Good) => PAPER_GOOD_RGB,
                (Palette::Paper, RoadClass::Bad) => PAPER_BAD_RGB,
                (Palette::Paper, _) => PAPER_GROUND_RGB,
                (Palette::Natural, RoadClass::Good) => [205, 205, 195],
                (Palette::Natural, RoadClass::Bad) => [176, 136, 88],
                (Palette::Natural, _) => {
                    let t = (terrain.as_slice().get(i).copied().unwrap_or(lo) - lo) / span;
                    natural_ground(t)
                }
            };
            (rgb, 255)
        };
        out.extend([rgb[0], rgb[1], rgb[2], alpha]);
    }
}

/// Valley greens to rock and snow with height (`t` from 0 at the lowest to 1 at the highest).
fn natural_ground(t: f32) -> [u8; 3] {
    let stops: [(f32, [f32; 3]); 4] = [
        (0.0, [62.0, 104.0, 48.0]),
        (0.45, [92.0, 118.0, 60.0]),
        (0.8, [128.0, 116.0, 98.0]),
        (1.0, [235.0, 235.0, 240.0]),
    ];
    let mut c = stops[0].1;
    for pair in stops.windows(2) {
        let ((t0, a), (t1, b)) = (pair[0], pair[1]);
        if t >= t0 && t <= t1 {
            let f = (t - t0) / (t1 - t0).max(1e-6);
            c = [
                a[0] + (b[0] - a[0]) * f,
                a[1] + (b[1] - a[1]) * f,
                a[2] + (b[2] - a[2]) * f,
            ];
        }
    }
    [c[0] as u8, c[1] as u8, c[2] as u8]
}

fn push_vertex(out: &mut Vec<f32>, p: Vec3, colour: [f32; 4]) {
    out.extend([p.x, p.y, p.z]);
    out.extend(colour);
}

/// A flat quad from `a` to `b`, `half_width` to each side in the ground plane.
fn push_segment(out: &mut Vec<f32>, a: Vec3, b: Vec3, half_width: f32, colour: [f32; 4]) {
    let along = Vec3::new(b.x - a.x, 0.0, b.z - a.z).normalize_or_zero();
    if along == Vec3::ZERO {
        return;
    }
    let side = Vec3::new(-along.z, 0.0, along.x) * half_width;
    // Extend each end by the half width so joints between segments close.
    let (a, b) = (a - along * half_width, b + along * half_width);
    for p in [a - side, a + side, b + side, a - side, b + side, b - side] {
        push_vertex(out, p, colour);
    }
}

/// The route as a ribbon `lift_m` above the ground.
fn push_ribbon(
    out: &mut Vec<f32>,
    world: &World,
    cells: &[Cell],
    width_m: f32,
    lift_m: f32,
    colour: [f32; 4],
) {
    let terrain = &world.scenario().terrain;
    let points: Vec<Vec3> = cells
        .iter()
        .map(|&c| cell_point(terrain, c) + Vec3::Y * lift_m)
        .collect();
    for pair in points.windows(2) {
        push_segment(out, pair[0], pair[1], width_m / 2.0, colour);
    }
}

/// A circle on the ground (the paper's fire sources).
#[allow(clippy::too_many_arguments)]
fn push_circle(
    out: &mut Vec<f32>,
    world: &World,
    centre_x_m: f32,
    centre_z_m: f32,
    radius_m: f32,
    width_m: f32,
    lift_m: f32,
    colour: [f32; 4],
) {
    let terrain = &world.scenario().terrain;
    let s = terrain.cell_size_m() as f32;
    let ground = |x: f32, z: f32| {
        let (cx, cy) = ((x / s).floor(), (z / s).floor());
        if cx < 0.0 || cy < 0.0 {
            return None;
        }
        terrain
            .elevations()
            .get(Cell::new(cx as u32, cy as u32))
            .map(|&e| e * VERTICAL_EXAGGERATION)
    };
    let segments = 72;
    let point = |i: i32| {
        let a = i as f32 / segments as f32 * std::f32::consts::TAU;
        let (x, z) = (
            centre_x_m + radius_m * a.cos(),
            centre_z_m + radius_m * a.sin(),
        );
        ground(x, z).map(|y| Vec3::new(x, y + lift_m, z))
    };
    for i in 0..segments {
        if let (Some(a), Some(b)) = (point(i), point(i + 1)) {
            push_segment(out, a, b, width_m / 2.0, colour);
        }
    }
}

/// An arrow in the sky over the north-west of the map, pointing where the wind blows to.
fn push_wind_arrow(out: &mut Vec<f32>, world: &World, extent_m: f32) {
    let wind = world.scenario().wind_at(world.time_s());
    let terrain = &world.scenario().terrain;
    let top = terrain
        .elevations()
        .as_slice()
        .iter()
        .fold(0.0f32, |m, &z| m.max(z))
        * VERTICAL_EXAGGERATION;
    let heading = ((wind.wind_from_deg + 180.0) as f32).to_radians();
    // East is +x, south is +z.
    let dir = Vec3::new(heading.sin(), 0.0, -heading.cos());
    let side = Vec3::new(-dir.z, 0.0, dir.x);
    let length = extent_m * (0.06 + 0.012 * wind.wind_speed_mps.min(10.0) as f32);
    let centre = Vec3::new(extent_m * 0.1, top + extent_m * 0.04, extent_m * 0.1);
    let colour = rgba(WIND_RGB, 1.0);
    let tail = centre - dir * length / 2.0;
    let neck = centre + dir * length * 0.15;
    let tip = centre + dir * length / 2.0;
    push_segment(out, tail, neck, length * 0.06, colour);
    for p in [
        neck - side * length * 0.18,
        tip,
        neck + side * length * 0.18,
    ] {
        push_vertex(out, p, colour);
    }
}
