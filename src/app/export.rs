//! What the app writes out: screenshots of the window or the view (PNG), the route (GeoJSON).

use std::path::{Path, PathBuf};
use std::sync::{Arc, mpsc};

use eframe::egui;

use crate::grid::Cell;
use crate::sim::World;

/// A screenshot on its way: where it goes, the part of the window to keep (points: left, top,
/// width, height; `None`: all of it), and whether the app closes after it (`--frames`).
struct Shot {
    image: mpsc::Receiver<Arc<egui::ColorImage>>,
    path: PathBuf,
    crop: Option<[f32; 4]>,
    close: bool,
}

/// At most one screenshot on its way.
#[derive(Default)]
pub(super) struct Shots {
    shot: Option<Shot>,
}

/// A screenshot that was saved (or failed to be): the status line, and whether to close now.
pub(super) struct Saved {
    pub message: String,
    pub close: bool,
}

impl Shots {
    pub fn is_pending(&self) -> bool {
        self.shot.is_some()
    }

    /// Asks the integration for the window's pixels; they are saved to `path` (cropped to
    /// `crop`, in points) when they arrive.
    pub fn ask(&mut self, ctx: &egui::Context, path: PathBuf, crop: Option<[f32; 4]>, close: bool) {
        let (tx, rx) = mpsc::channel();
        let waker = ctx.clone();
        ctx.request_screenshot(move |image| {
            tx.send(image).ok();
            waker.request_repaint();
        });
        self.shot = Some(Shot {
            image: rx,
            path,
            crop,
            close,
        });
    }

    /// Saves the screenshot if its pixels have arrived.
    pub fn poll(&mut self, ctx: &egui::Context) -> Option<Saved> {
        let image = self.shot.as_ref()?.image.try_recv().ok()?;
        let shot = self.shot.take()?;
        let message = match save_png(&image, shot.crop, ctx.pixels_per_point(), &shot.path) {
            Ok(()) => format!("saved {}", shot.path.display()),
            Err(e) => format!("could not save {}: {e}", shot.path.display()),
        };
        Some(Saved {
            message,
            close: shot.close,
        })
    }
}

/// Writes a screenshot (or its `crop`, in points) as a PNG, whole or not at all.
fn save_png(
    image: &egui::ColorImage,
    crop: Option<[f32; 4]>,
    pixels_per_point: f32,
    path: &Path,
) -> Result<(), String> {
    let [w, h] = image.size;
    let rgba: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
    let mut img = image::RgbaImage::from_raw(w as u32, h as u32, rgba)
        .ok_or_else(|| "bad screenshot size".to_string())?;
    if let Some([left, top, width, height]) = crop {
        let px = |v: f32| (v * pixels_per_point).round().max(0.0) as u32;
        let (x, y) = (px(left).min(w as u32), px(top).min(h as u32));
        let (cw, ch) = (
            px(width).min(w as u32 - x).max(1),
            px(height).min(h as u32 - y).max(1),
        );
        img = image::imageops::crop_imm(&img, x, y, cw, ch).to_image();
    }
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| e.to_string())?;
    crate::io::write_atomically(path, &png).map_err(|e| e.to_string())
}

/// Writes the route ahead as GeoJSON; the message for the status line.
pub(super) fn export_route(world: &World, path: &Path) -> String {
    let Some(georef) = &world.scenario().georef else {
        return "the map is not georeferenced".into();
    };
    let cells: Vec<Cell> = world.route_ahead().to_vec();
    let feature = crate::geo::geojson::route_feature(
        georef,
        &cells,
        serde_json::json!({
            "planner": world.scenario().file.planner.kind,
            "cost": world.route().map(|r| r.cost),
            "length_m": world.route().map(|r| r.length_m),
        }),
    );
    let text = match serde_json::to_string(&crate::geo::geojson::feature_collection(vec![feature]))
    {
        Ok(t) => t,
        Err(e) => return format!("could not write {}: {e}", path.display()),
    };
    match crate::io::write_atomically(path, text.as_bytes()) {
        Ok(()) => format!("wrote {}", path.display()),
        Err(e) => format!("could not write {}: {e}", path.display()),
    }
}
