//! The 3D renderer (the only module, with the app's paint callback in [`blit`], that touches
//! `wgpu`).
//!
//! A plain struct over a device: [`Renderer::new`] builds the pipelines for a colour format,
//! [`Renderer::prepare`] uploads what a [`Frame`] of the `World` shows, and [`Renderer::draw`]
//! records it into a render pass that has a colour target of that format and a
//! [`DEPTH_FORMAT`] depth target. The same renderer draws in the app (through an egui paint
//! callback, [`blit`]) and offscreen ([`offscreen`]), so the screenshots and the GPU tests see
//! exactly what the app shows.
//!
//! What is drawn is built on the CPU, free of wgpu, one file per primitive: [`terrain`] (the
//! mesh and the cell colours), [`lines`] (ribbons, rings, the wind arrow), [`billboards`]
//! (smoke, markers); [`gpu_data`] holds the structs they fill, laid out as the shader reads
//! them; [`world_space`] maps grid cells into the render frame and back (picking); [`frame`]
//! says what one frame shows. Rendered frames become a captioned animation through
//! [`caption`] and [`animation`] (CPU image work only).

pub mod animation;
pub mod billboards;
pub mod blit;
pub mod camera;
pub mod caption;
pub mod frame;
pub mod gpu_data;
pub mod lines;
pub mod offscreen;
pub mod surface;
pub mod terrain;
pub mod world_space;

pub use frame::{Frame, Layers, Palette};

use std::borrow::Cow;

use wgpu::util::DeviceExt as _;

use crate::style::{self, rgba};
use gpu_data::{Billboard, FlatVertex, Globals, TerrainVertex};
use lines::Ring;

pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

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

/// A vertex or instance buffer of `T` that grows when what it must hold outgrows it.
struct GrowingBuffer<T> {
    buffer: wgpu::Buffer,
    capacity_bytes: u64,
    label: &'static str,
    /// How many vertices or instances it holds now.
    count: u32,
    _of: std::marker::PhantomData<T>,
}

impl<T: bytemuck::Pod> GrowingBuffer<T> {
    const INITIAL_BYTES: u64 = 4096;

    fn new(device: &wgpu::Device, label: &'static str) -> Self {
        Self {
            buffer: Self::make(device, label, Self::INITIAL_BYTES),
            capacity_bytes: Self::INITIAL_BYTES,
            label,
            count: 0,
            _of: std::marker::PhantomData,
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

    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, data: &[T]) {
        let bytes: &[u8] = bytemuck::cast_slice(data);
        let needed = bytes.len() as u64;
        if needed > self.capacity_bytes {
            self.capacity_bytes = needed.next_power_of_two();
            self.buffer = Self::make(device, self.label, self.capacity_bytes);
        }
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
        self.count = data.len() as u32;
    }
}

/// The static part of a scene: the terrain mesh and the cell texture's size.
/// One level of detail of the terrain mesh.
struct MeshGpu {
    stride: u32,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

struct SceneGpu {
    id: u64,
    /// The terrain mesh's levels of detail, finest first ([`surface::lod_strides`]).
    meshes: Vec<MeshGpu>,
    /// The level the last `prepare` chose for its view.
    lod: usize,
    cell_texture: wgpu::Texture,
    /// Cells a side of one texel of `cell_texture` (1 unless the map passes the GPU's
    /// largest texture), and the texture's size.
    cells_per_texel: u32,
    texture_size: (u32, u32),
    bind_group: wgpu::BindGroup,
    /// What the cell texture was last built from: (steps, palette, layers.fire, layers.risk,
    /// layers.departure).
    cells_key: Option<(u64, Palette, bool, bool, bool)>,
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
    flat: GrowingBuffer<FlatVertex>,
    smoke: GrowingBuffer<Billboard>,
    markers: GrowingBuffer<Billboard>,
    /// The device's largest 2D texture side.
    max_texture_side: u32,
    /// CPU copies reused from frame to frame (no allocation per frame once they have grown).
    cell_rgba: Vec<u8>,
    /// `cell_rgba` reduced to the texture's size, for maps larger than it.
    cell_rgba_reduced: Vec<u8>,
    flat_cpu: Vec<FlatVertex>,
    smoke_cpu: Vec<Billboard>,
    markers_cpu: Vec<Billboard>,
}

impl Renderer {
    pub fn new(device: &wgpu::Device, color_format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("emberpath scene"),
            source: wgpu::ShaderSource::Wgsl(Cow::Borrowed(include_str!(
                "../../shaders/scene.wgsl"
            ))),
        });
        let [texture, sampler] = gpu_data::sampled_texture_entries(1);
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
        use gpu_data::{BILLBOARD_ATTRS, Billboard, FLAT_ATTRS, FlatVertex, TERRAIN_ATTRS};
        use wgpu::VertexStepMode::{Instance, Vertex};
        let terrain_layout = gpu_data::layout::<TerrainVertex>(&TERRAIN_ATTRS, Vertex);
        let flat_layout = gpu_data::layout::<FlatVertex>(&FLAT_ATTRS, Vertex);
        let billboard_layout = gpu_data::layout::<Billboard>(&BILLBOARD_ATTRS, Instance);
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
            size: size_of::<Globals>() as u64,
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
            max_texture_side: device.limits().max_texture_dimension_2d,
            cell_rgba: Vec::new(),
            cell_rgba_reduced: Vec::new(),
            flat_cpu: Vec::new(),
            smoke_cpu: Vec::new(),
            markers_cpu: Vec::new(),
        }
    }

    /// The background colour a pass should clear to.
    pub fn clear_color() -> wgpu::Color {
        let [r, g, b] = style::SKY_RGB;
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
        let key = (
            world.steps(),
            frame.palette,
            frame.layers.fire,
            frame.layers.risk,
            frame.layers.departure,
        );
        if scene.cells_key != Some(key) {
            terrain::fill_cell_colours(&mut self.cell_rgba, world, frame.palette, &frame.layers);
            let (w, h) = scene.texture_size;
            let texels = if scene.cells_per_texel > 1 {
                terrain::reduce_cell_colours(
                    &self.cell_rgba,
                    world,
                    scene.cells_per_texel,
                    &mut self.cell_rgba_reduced,
                );
                &self.cell_rgba_reduced
            } else {
                &self.cell_rgba
            };
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &scene.cell_texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                texels,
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

        let globals = globals(frame);
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));

        // The mesh for this view, and the surface it draws for what lies on the ground.
        let (w, h) = (terrain.elevations().width(), terrain.elevations().height());
        let strides: Vec<u32> = scene.meshes.iter().map(|m| m.stride).collect();
        let clip_from_world = glam::Mat4::from_cols_array_2d(&globals.clip_from_world);
        scene.lod = surface::extent_px(terrain, clip_from_world, frame.size_px)
            .map_or(0, |px| surface::choose_lod(&strides, w.max(h), px));
        let ground = surface::Surface::new(terrain, strides.get(scene.lod).copied().unwrap_or(1));

        let extent_m = world_space::extent_m(terrain);
        let cell_m = terrain.cell_size_m() as f32;

        // Flat geometry: route, travelled path, the paper's circles, the wind arrow.
        let flat = &mut self.flat_cpu;
        flat.clear();
        // Just above the ground (a depth bias does the rest), so that the ribbon lies on its
        // road from any angle rather than floating beside it.
        let lift = cell_m * 0.4;
        if frame.layers.route {
            let width = (cell_m * 2.4).max(extent_m / 320.0);
            let travelled = world.travelled();
            let colour = rgba(style::TRAVELLED_RGB, 1.0);
            lines::push_ribbon(flat, &ground, &travelled, width * 0.6, lift * 0.9, colour);
            // Coloured by the forecast's risk, cell by cell, where there is one to rate it.
            let risk = world.route_ahead_risk().filter(|_| frame.layers.risk);
            let colour_of = |k: usize| match &risk {
                Some(r) => rgba(style::route_risk_rgb(r[k + 1]), 1.0),
                None => rgba(style::ROUTE_RGB, 1.0),
            };
            let ahead = world.route_ahead();
            lines::push_ribbon_by(flat, &ground, ahead, width, lift, colour_of);
        }
        if frame.layers.fire {
            for source in world.paper_sources() {
                if source.starts_in_steps > 0 || source.radius_cells <= 0.0 {
                    continue;
                }
                let ring = Ring {
                    centre_x_m: (source.x as f32 + 0.5) * cell_m,
                    centre_z_m: (source.y as f32 + 0.5) * cell_m,
                    radius_m: source.radius_cells as f32 * cell_m,
                    width_m: (cell_m * 1.2).max(extent_m / 600.0),
                    lift_m: lift,
                };
                lines::push_ring(flat, &ground, &ring, rgba(style::CIRCLE_RGB, 0.9));
            }
        }
        if frame.layers.wind {
            let colour = rgba(style::WIND_RGB, 1.0);
            lines::push_wind_arrow(flat, terrain, world.wind(), extent_m, colour);
        }
        self.flat.write(device, queue, flat);

        // Smoke billboards, fainter where the concentration is low.
        self.smoke_cpu.clear();
        if frame.layers.smoke
            && let Some(s) = world.smoke()
        {
            let base_half = (cell_m * 2.0).max(extent_m / 450.0);
            billboards::push_smoke(&mut self.smoke_cpu, terrain, s, base_half);
        }
        self.smoke.write(device, queue, &self.smoke_cpu);

        // Markers: start, every exit, the evacuee and any pins.
        let markers = &mut self.markers_cpu;
        markers.clear();
        if frame.layers.markers {
            let half = (cell_m * 3.0).max(extent_m / 110.0);
            for &(cell, rgb) in frame.pins {
                markers.push(billboards::marker(terrain, cell, rgb, half * 0.6));
            }
            markers.push(billboards::marker(
                terrain,
                world.start(),
                style::START_RGB,
                half,
            ));
            for &exit in world.exits() {
                markers.push(billboards::marker(terrain, exit, style::GOAL_RGB, half));
            }
            // Smaller, so the start still shows round it before the evacuee leaves.
            let evacuee =
                billboards::marker(terrain, world.evacuee(), style::EVACUEE_RGB, half * 0.5);
            markers.push(evacuee);
        }
        self.markers.write(device, queue, markers);
    }

    fn build_scene(&self, device: &wgpu::Device, frame: &Frame<'_>) -> SceneGpu {
        let terrain = &frame.world.scenario().terrain;
        let (w, h) = (terrain.elevations().width(), terrain.elevations().height());
        let meshes = surface::lod_strides(w, h)
            .into_iter()
            .map(|stride| {
                let (vertices, indices) = surface::terrain_mesh(terrain, stride);
                MeshGpu {
                    stride,
                    vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("terrain vertices"),
                        contents: bytemuck::cast_slice::<TerrainVertex, u8>(&vertices),
                        usage: wgpu::BufferUsages::VERTEX,
                    }),
                    indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("terrain indices"),
                        contents: bytemuck::cast_slice::<u32, u8>(&indices),
                        usage: wgpu::BufferUsages::INDEX,
                    }),
                    index_count: indices.len() as u32,
                }
            })
            .collect();
        // A map larger than the GPU's largest texture is shown at a coarser texel.
        let k = terrain::cells_per_texel(w, h, self.max_texture_side);
        let texture_size = (w.div_ceil(k), h.div_ceil(k));
        let cell_texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("cell colours"),
            size: wgpu::Extent3d {
                width: texture_size.0,
                height: texture_size.1,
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
            meshes,
            lod: 0,
            cell_texture,
            cells_per_texel: k,
            texture_size,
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
        if let Some(mesh) = scene.meshes.get(scene.lod).filter(|m| m.index_count > 0) {
            pass.set_pipeline(&self.terrain_pipeline);
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.index_count, 0, 0..1);
        }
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

    /// The stride (cells between vertices) of the terrain mesh the last `prepare` chose.
    pub fn terrain_stride(&self) -> Option<u32> {
        let scene = self.scene.as_ref()?;
        scene.meshes.get(scene.lod).map(|m| m.stride)
    }

    /// Smoke billboards uploaded by the last `prepare`.
    pub fn smoke_count(&self) -> u32 {
        self.smoke.count
    }
}

/// The frame's uniforms: the camera, its axes for billboards, the clock and the switches.
fn globals(frame: &Frame<'_>) -> Globals {
    let (w_px, h_px) = frame.size_px;
    let aspect = w_px as f32 / h_px.max(1) as f32;
    let clip_from_world = frame.camera.clip_from_world(aspect);
    let world_from_view = frame.camera.view_from_world().inverse();
    let right = world_from_view.x_axis.truncate().normalize_or_zero();
    let up = world_from_view.y_axis.truncate().normalize_or_zero();
    let flag = |on: bool| if on { 1.0 } else { 0.0 };
    Globals {
        clip_from_world: clip_from_world.to_cols_array_2d(),
        camera_right: [right.x, right.y, right.z, 0.0],
        camera_up: [up.x, up.y, up.z, 0.0],
        params: [
            frame.clock_s,
            flag(frame.palette == Palette::Natural),
            flag(frame.layers.shading),
            0.0,
        ],
    }
}
