//! `render --animate`: the run as a GIF or APNG, a captioned frame per asked step, and its bad
//! inputs refused before any output.

use std::process::Command;

use image::AnimationDecoder;

use crate::common::scratch;
use crate::harness::gpu;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_emberpath"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run emberpath")
}

fn frames_of(path: &std::path::Path) -> Vec<image::Frame> {
    let bytes = std::io::Cursor::new(std::fs::read(path).expect("the animation"));
    if path.extension().is_some_and(|e| e == "gif") {
        image::codecs::gif::GifDecoder::new(bytes)
            .expect("a GIF")
            .into_frames()
            .collect_frames()
            .expect("frames")
    } else {
        image::codecs::png::PngDecoder::new(bytes)
            .expect("a PNG")
            .apng()
            .expect("an APNG")
            .into_frames()
            .collect_frames()
            .expect("frames")
    }
}

#[test]
fn the_run_is_written_as_a_captioned_animation() {
    if gpu().is_none() {
        return;
    }
    let dir = scratch("animate");
    for name in ["run.gif", "run.png"] {
        let out = dir.join(name);
        let o = run(&[
            "render",
            "--animate",
            "--to-step",
            "21",
            "--every",
            "8",
            "--fps",
            "5",
            "--size",
            "320x180",
            "--out",
            out.to_str().expect("path"),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let frames = frames_of(&out);
        // Steps 0, 8, 16 and the last asked, 21.
        assert_eq!(frames.len(), 4, "{name}");
        for f in &frames {
            assert_eq!(f.buffer().dimensions(), (320, 180), "{name}");
            let (num, den) = f.delay().numer_denom_ms();
            assert!(
                (f64::from(num) / f64::from(den) - 200.0).abs() < 1.0,
                "{name}: 5 fps"
            );
            // The caption: light text on the dark band at the bottom.
            let text = (150..180)
                .flat_map(|y| (0..320).map(move |x| (x, y)))
                .filter(|&(x, y)| f.buffer().get_pixel(x, y).0[0] > 200)
                .count();
            assert!(text > 100, "{name}: {text} caption pixels");
        }
        // The scene above the caption changes between the first and the last frame (the fire,
        // the evacuee), and so does the caption (time and step).
        let changed = |rows: std::ops::Range<u32>| {
            rows.flat_map(|y| (0..320).map(move |x| (x, y)))
                .filter(|&(x, y)| {
                    frames[0].buffer().get_pixel(x, y) != frames[3].buffer().get_pixel(x, y)
                })
                .count()
        };
        let (scene, caption) = (changed(0..140), changed(150..180));
        assert!(
            scene > 30 && caption > 20,
            "{name}: {scene} scene and {caption} caption pixels changed"
        );
    }
    // Bad ranges, intervals and outputs: an error naming the flag, no file.
    let out = dir.join("bad.gif");
    let path = out.to_str().expect("path");
    for (args, says) in [
        (vec!["--every", "0"], "--every 0"),
        (vec!["--to-step", "100000"], "outside the run"),
        (vec!["--from-step", "100000"], "outside the run"),
        (
            vec!["--from-step", "5", "--to-step", "2"],
            "before --from-step",
        ),
        (vec!["--fps", "500"], "--fps"),
    ] {
        let mut all = vec!["render", "--animate", "--size", "64x36", "--out", path];
        all.extend(args.iter().copied());
        let o = run(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(says), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} left a file");
    }
    let o = run(&[
        "render",
        "--animate",
        "--out",
        dir.join("run.mp4").to_str().expect("p"),
    ]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("GIF"));
    let o = run(&[
        "render",
        "--every",
        "2",
        "--out",
        dir.join("x.png").to_str().expect("p"),
    ]);
    assert!(!o.status.success(), "--every without --animate");
}
