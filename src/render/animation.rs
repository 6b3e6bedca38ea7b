//! Frames written as one animation: GIF (the `image` crate's encoder, a palette per frame) or
//! APNG (the `png` crate's, lossless), streamed to the output as they come so that a long run
//! does not hold its frames in memory.

use std::io::Write;
use std::path::Path;
use std::time::Duration;

use image::RgbaImage;
use image::codecs::gif::{GifEncoder, Repeat};

/// Most frames a second the export takes (GIF's delays are whole hundredths of a second).
pub const MAX_FPS: f64 = 50.0;

/// The animation formats, by the output's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnimationFormat {
    Gif,
    Apng,
}

impl AnimationFormat {
    /// `.gif` or `.png` (APNG); `None` for any other extension.
    pub fn from_path(path: &Path) -> Option<Self> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "gif" => Some(Self::Gif),
            "png" | "apng" => Some(Self::Apng),
            _ => None,
        }
    }
}

/// Why an animation could not be written.
#[derive(Debug, thiserror::Error)]
pub enum AnimationError {
    #[error("frame {index} is {got:?} pixels, the animation's frames are {want:?}")]
    FrameSize {
        index: u32,
        got: (u32, u32),
        want: (u32, u32),
    },
    #[error("{frames} frames were announced and {written} written")]
    FrameCount { frames: u32, written: u32 },
    #[error("frames a second must be in (0, {MAX_FPS}], got {0}")]
    Fps(f64),
    #[error("encoding the GIF: {0}")]
    Gif(#[from] image::ImageError),
    #[error("encoding the APNG: {0}")]
    Png(#[from] png::EncodingError),
}

enum Encoder<W: Write> {
    Gif(GifEncoder<W>),
    Apng(png::Writer<W>),
}

/// Writes `frames` frames of `size` pixels at `fps` to `out`, one [`AnimationWriter::push`] at
/// a time, looping forever.
pub struct AnimationWriter<W: Write> {
    encoder: Encoder<W>,
    size: (u32, u32),
    frames: u32,
    written: u32,
    delay: Duration,
}

impl<W: Write> AnimationWriter<W> {
    pub fn new(
        out: W,
        format: AnimationFormat,
        size: (u32, u32),
        frames: u32,
        fps: f64,
    ) -> Result<Self, AnimationError> {
        if !(fps.is_finite() && fps > 0.0 && fps <= MAX_FPS) {
            return Err(AnimationError::Fps(fps));
        }
        let encoder = match format {
            AnimationFormat::Gif => {
                // Speed 10 of 1–30: NeuQuant's palettes a little coarser than its best, several
                // times faster.
                let mut gif = GifEncoder::new_with_speed(out, 10);
                gif.set_repeat(Repeat::Infinite)?;
                Encoder::Gif(gif)
            }
            AnimationFormat::Apng => {
                let mut png = png::Encoder::new(out, size.0, size.1);
                png.set_color(png::ColorType::Rgba);
                png.set_depth(png::BitDepth::Eight);
                png.set_animated(frames.max(1), 0)?;
                // The delay as a fraction of a second: 100 / (100 × fps).
                png.set_frame_delay(100, (fps * 100.0).round() as u16)?;
                Encoder::Apng(png.write_header()?)
            }
        };
        Ok(Self {
            encoder,
            size,
            frames,
            written: 0,
            delay: Duration::from_secs_f64(1.0 / fps),
        })
    }

    /// Adds the next frame.
    pub fn push(&mut self, frame: RgbaImage) -> Result<(), AnimationError> {
        if frame.dimensions() != self.size {
            return Err(AnimationError::FrameSize {
                index: self.written,
                got: frame.dimensions(),
                want: self.size,
            });
        }
        if self.written >= self.frames {
            return Err(AnimationError::FrameCount {
                frames: self.frames,
                written: self.written + 1,
            });
        }
        match &mut self.encoder {
            Encoder::Gif(gif) => {
                let delay = image::Delay::from_saturating_duration(self.delay);
                gif.encode_frame(image::Frame::from_parts(frame, 0, 0, delay))?;
            }
            Encoder::Apng(png) => png.write_image_data(frame.as_raw())?,
        }
        self.written += 1;
        Ok(())
    }

    /// Ends the file; every announced frame must have been pushed.
    pub fn finish(self) -> Result<(), AnimationError> {
        if self.written != self.frames {
            return Err(AnimationError::FrameCount {
                frames: self.frames,
                written: self.written,
            });
        }
        match self.encoder {
            // The GIF's trailer is written when its encoder is dropped.
            Encoder::Gif(gif) => drop(gif),
            Encoder::Apng(png) => png.finish()?,
        }
        Ok(())
    }
}

/// How every frame of an animated run looks: its size, palette, layers and a fixed camera.
#[derive(Clone, Copy, Debug)]
pub struct Look {
    pub size_px: (u32, u32),
    pub palette: super::Palette,
    pub layers: super::Layers,
    pub camera: super::camera::OrbitCamera,
}

/// Why an animated run stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunAnimationError {
    #[error(transparent)]
    Render(#[from] super::RenderError),
    #[error(transparent)]
    Animation(#[from] AnimationError),
}

/// The caption of a frame: the scenario, time and step; the wind, the planner, the outcome so
/// far and P(safe) where the planner rates its route.
pub fn caption(world: &crate::sim::World) -> Vec<String> {
    let t = world.time_s().max(0.0).round() as u64;
    let wind = world.wind();
    let mut second = format!(
        "wind {:.1} m/s from {:.0} deg   {}   {}",
        wind.speed_mps,
        wind.from_deg,
        world.scenario().file.planner.kind,
        world.outcome().name()
    );
    if let Some(p) = world.p_safe() {
        second.push_str(&format!("   P(safe) {:.0}%", p * 100.0));
    }
    vec![
        format!(
            "{}   t {}:{:02}:{:02}   step {}",
            world.scenario().name,
            t / 3600,
            t / 60 % 60,
            t % 60,
            world.steps()
        ),
        second,
    ]
}

/// Steps `world` on through `steps` (ascending, none before its present step), drawing and
/// captioning a frame at each into `writer`, which it finishes; `on_frame(k)` after frame `k`.
pub fn write_run<W: Write>(
    gpu: &super::offscreen::Gpu,
    renderer: &mut super::Renderer,
    world: &mut crate::sim::World,
    steps: &[u64],
    look: &Look,
    mut writer: AnimationWriter<W>,
    mut on_frame: impl FnMut(usize),
) -> Result<(), RunAnimationError> {
    for (k, &step) in steps.iter().enumerate() {
        while world.steps() < step && !world.is_finished() {
            world.step();
        }
        let frame = super::Frame {
            world: &*world,
            scene_id: 1,
            camera: look.camera,
            size_px: look.size_px,
            palette: look.palette,
            layers: look.layers,
            // Flicker follows simulated time, so that it moves from frame to frame.
            clock_s: world.time_s() as f32,
            pins: &[],
        };
        let mut image = super::offscreen::render_image(gpu, renderer, &frame)?;
        super::caption::burn_caption(&mut image, &caption(world));
        writer.push(image)?;
        on_frame(k);
    }
    writer.finish()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{AnimationDecoder, Rgba};

    fn frames() -> Vec<RgbaImage> {
        (0..3u8)
            .map(|k| RgbaImage::from_pixel(16, 8, Rgba([80 * k, 200 - 60 * k, 30, 255])))
            .collect()
    }

    fn write(format: AnimationFormat) -> Vec<u8> {
        let mut bytes = Vec::new();
        let mut w = AnimationWriter::new(&mut bytes, format, (16, 8), 3, 5.0).expect("writer");
        for f in frames() {
            w.push(f).expect("frame");
        }
        w.finish().expect("finish");
        bytes
    }

    /// Both formats decode back to the frames, in order, with their delay.
    #[test]
    fn gif_and_apng_read_back_as_the_frames_written() {
        for format in [AnimationFormat::Gif, AnimationFormat::Apng] {
            let bytes = write(format);
            let cursor = std::io::Cursor::new(bytes);
            let decoded: Vec<image::Frame> = match format {
                AnimationFormat::Gif => image::codecs::gif::GifDecoder::new(cursor)
                    .expect("gif")
                    .into_frames()
                    .collect_frames()
                    .expect("frames"),
                AnimationFormat::Apng => image::codecs::png::PngDecoder::new(cursor)
                    .expect("png")
                    .apng()
                    .expect("apng")
                    .into_frames()
                    .collect_frames()
                    .expect("frames"),
            };
            assert_eq!(decoded.len(), 3, "{format:?}");
            for (got, want) in decoded.iter().zip(frames()) {
                let p = got.buffer().get_pixel(3, 3);
                let q = want.get_pixel(3, 3);
                for c in 0..3 {
                    assert!(p.0[c].abs_diff(q.0[c]) <= 8, "{format:?}: {p:?} vs {q:?}");
                }
                let (num, den) = got.delay().numer_denom_ms();
                assert!(
                    (f64::from(num) / f64::from(den) - 200.0).abs() < 1.0,
                    "{format:?}"
                );
            }
        }
    }

    #[test]
    fn wrong_frames_are_refused() {
        let mut bytes = Vec::new();
        let mut w =
            AnimationWriter::new(&mut bytes, AnimationFormat::Apng, (16, 8), 2, 5.0).expect("w");
        assert!(matches!(
            w.push(RgbaImage::new(8, 8)),
            Err(AnimationError::FrameSize { .. })
        ));
        w.push(frames().remove(0)).expect("frame");
        assert!(matches!(w.finish(), Err(AnimationError::FrameCount { .. })));
        assert!(AnimationWriter::new(Vec::new(), AnimationFormat::Gif, (4, 4), 1, 0.0).is_err());
        assert_eq!(
            AnimationFormat::from_path(Path::new("a/RUN.GIF")),
            Some(AnimationFormat::Gif)
        );
        assert_eq!(AnimationFormat::from_path(Path::new("run.mp4")), None);
    }
}
