//! On the GPU (lavapipe in CI), by subject: the offscreen renderer and the render command
//! ([`offscreen`]), the animated export ([`animation`]), the real window under Xvfb ([`window`]), the side panel in a kittest harness
//! ([`panel`]), clicks and the camera on the view ([`camera`]). [`harness`] builds what they
//! share. Without an adapter (or Xvfb) these print a skip line; EMBERPATH_REQUIRE_GPU=1 fails
//! instead.

#[path = "../common/mod.rs"]
mod common;
#[path = "../rerun_check/mod.rs"]
mod rerun_check;

mod animation;
mod camera;
mod harness;
mod offscreen;
mod panel;
mod window;
