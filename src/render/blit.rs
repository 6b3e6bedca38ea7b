//! The scene inside egui: the [`Renderer`] draws into its own colour and depth target (so it has
//! a depth buffer of its own), and a paint callback copies that image into egui's pass.
//!
//! As in egui's `custom3d_wgpu`, the resources are made once and kept in egui_wgpu's callback
//! resources ([`SceneResources`]); the callback itself ([`Blit`]) carries nothing per frame.

use super::Renderer;
use super::frame::Frame;
use super::gpu_data::sampled_texture_entries;
use super::offscreen::{COLOR_FORMAT, Target};

/// The renderer, its target and the blit pipeline, kept in egui_wgpu's callback resources.
pub struct SceneResources {
    renderer: Renderer,
    target: Option<Target>,
    blit_pipeline: wgpu::RenderPipeline,
    blit_layout: wgpu::BindGroupLayout,
    blit_sampler: wgpu::Sampler,
    blit_group: Option<wgpu::BindGroup>,
}

impl SceneResources {
    /// Made once, for egui's target format.
    pub fn new(device: &wgpu::Device, target_format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("blit"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/blit.wgsl").into()),
        });
        let blit_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blit"),
            entries: &sampled_texture_entries(0),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("blit"),
            bind_group_layouts: &[Some(&blit_layout)],
            immediate_size: 0,
        });
        let blit_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("blit"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("blit_vs"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("blit_fs"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: target_format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let blit_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("blit"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Self {
            renderer: Renderer::new(device, COLOR_FORMAT),
            target: None,
            blit_pipeline,
            blit_layout,
            blit_sampler,
            blit_group: None,
        }
    }

    /// Draws the frame into the offscreen target (resized to the view) and submits it.
    pub fn render(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &Frame<'_>) {
        let (w, h) = frame.size_px;
        let resized = self
            .target
            .as_ref()
            .is_none_or(|t| t.width != w || t.height != h);
        if resized {
            let Ok(target) = Target::new(device, w, h, COLOR_FORMAT) else {
                return;
            };
            self.blit_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("blit"),
                layout: &self.blit_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(&target.color_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::Sampler(&self.blit_sampler),
                    },
                ],
            }));
            self.target = Some(target);
        }
        let Some(target) = &self.target else {
            return;
        };
        self.renderer.prepare(device, queue, frame);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("scene"),
        });
        target.record(&mut encoder, &self.renderer);
        queue.submit([encoder.finish()]);
    }
}

/// The paint callback: copies the rendered scene into egui's pass.
pub struct Blit;

impl egui_wgpu::CallbackTrait for Blit {
    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        callback_resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(res) = callback_resources.get::<SceneResources>() else {
            return;
        };
        let Some(group) = &res.blit_group else {
            return;
        };
        render_pass.set_pipeline(&res.blit_pipeline);
        render_pass.set_bind_group(0, group, &[]);
        render_pass.draw(0..3, 0..1);
    }
}

/// The paint callback that shows the scene over `rect`, for a painter.
pub fn scene_callback(rect: egui::Rect) -> egui::PaintCallback {
    egui_wgpu::Callback::new_paint_callback(rect, Blit)
}
