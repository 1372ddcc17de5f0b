//! Frames on disk: PNG sequences `<dir>/camera_000000.png`, `<dir>/overview_000000.png`, ...
//! written by a [`FrameWriter`] on its own thread behind a bounded queue, so the simulation
//! does not wait on PNG encoding; plus the PNG helpers of `followbot render`.
//!
//! Files are written atomically (a temporary name in the same folder, then a rename), so a
//! reader never sees half a PNG. The first error stops the writer and is returned by the next
//! [`FrameWriter::push`] or by [`FrameWriter::finish`]: none is lost.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;

use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

use crate::output::write_atomic;
use crate::types::Frame;
use crate::{Error, Result};

/// Frames queued for the writer thread before `push` blocks.
pub const DEFAULT_QUEUE: usize = 8;

/// Which image sequence a frame belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stream {
    /// The robot's camera: `camera_NNNNNN.png`.
    Camera,
    /// The overview camera: `overview_NNNNNN.png`.
    Overview,
}

impl Stream {
    /// The file name prefix.
    pub fn prefix(self) -> &'static str {
        match self {
            Stream::Camera => "camera",
            Stream::Overview => "overview",
        }
    }
}

/// The path of frame `index` of `stream` in `dir`: `<dir>/<prefix>_<6-digit index>.png`.
pub fn frame_path(dir: &Path, stream: Stream, index: u64) -> PathBuf {
    dir.join(format!("{}_{index:06}.png", stream.prefix()))
}

fn png_error(path: &Path, e: image::ImageError) -> Error {
    Error::io("encoding PNG", path, std::io::Error::other(e))
}

/// Encodes RGB8 pixels (`w * h * 3` bytes, row 0 at the top) as a PNG with fast compression.
/// `path` names the file in errors.
pub fn encode_rgb(rgb: &[u8], w: u32, h: u32, path: &Path) -> Result<Vec<u8>> {
    let mut out = Vec::with_capacity(rgb.len() / 4 + 1024);
    // Sub suits rendered images (long flat runs along rows) and is cheap.
    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Sub)
        .write_image(rgb, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|e| png_error(path, e))?;
    Ok(out)
}

/// Encodes 16-bit grey values as a PNG (fast compression).
pub fn encode_gray16(values: &[u16], w: u32, h: u32, path: &Path) -> Result<Vec<u8>> {
    // PngEncoder takes 16-bit samples in native byte order and writes them big-endian.
    let bytes: &[u8] = bytemuck::cast_slice(values);
    let mut out = Vec::with_capacity(bytes.len() / 4 + 1024);
    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Up)
        .write_image(bytes, w, h, image::ExtendedColorType::L16)
        .map_err(|e| png_error(path, e))?;
    Ok(out)
}

/// Depth in metres to 16-bit millimetres: 0 where there is no depth (inf, NaN, <= 0),
/// saturated at 65535 (65.535 m).
pub fn depth_to_mm(depth: &[f32]) -> Vec<u16> {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        return unsafe { depth_to_mm_avx2(depth) };
    }
    depth_to_mm_portable(depth)
}

/// [`depth_to_mm`] as the baseline target compiles it (SSE2 on x86-64: four at a time);
/// always inlined, so that [`depth_to_mm_avx2`] compiles the same loop for AVX2.
#[inline(always)]
fn depth_to_mm_portable(depth: &[f32]) -> Vec<u16> {
    depth.iter().map(|&d| mm_of(d)).collect()
}

/// The same loop compiled for AVX2 (eight at a time): the same IEEE operations, so the same
/// values; a recording converts every frame's depth on the writer thread.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn depth_to_mm_avx2(depth: &[f32]) -> Vec<u16> {
    depth_to_mm_portable(depth)
}

/// One depth in metres as [`depth_to_mm`] gives it, rounded half away from zero. An `f32`
/// times 1000 has at most 34 significant bits, so adding a half is exact in `f64` and its
/// floor is that rounding (no libm call: this runs for every pixel of a recorded frame).
#[inline]
pub fn mm_of(d: f32) -> u16 {
    // Branch-free, so that a frame's worth vectorises: the value is clamped to [1, 65535]
    // (NaN and infinities too, then masked), truncated (a positive's floor), and kept only
    // for a finite positive depth.
    let keep = d > 0.0 && d < f32::INFINITY;
    let d = if keep { d } else { 0.0 };
    let x = (d as f64 * 1000.0 + 0.5).clamp(1.0, 65535.0);
    // SAFETY: `d` is finite, so `x` is a number in [1, 65535], which an i32 holds; the
    // checked `as` would add a NaN test per pixel that keeps the loop from vectorising.
    let mm = unsafe { x.to_int_unchecked::<i32>() } as u16;
    mm * u16::from(keep)
}

struct Job {
    path: PathBuf,
    frame: Arc<Frame>,
}

/// Counts of frames handed to the writer, per stream.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FramesWritten {
    /// Robot-camera frames.
    pub camera: u64,
    /// Overview frames.
    pub overview: u64,
}

/// PNG sequences written on a background thread.
pub struct FrameWriter {
    dir: PathBuf,
    tx: Option<SyncSender<Job>>,
    thread: Option<JoinHandle<Result<()>>>,
    counts: FramesWritten,
}

fn run(rx: Receiver<Job>) -> Result<()> {
    // Stops at the first error: returning drops the receiver, so the next push sees it.
    for job in rx {
        let f = &job.frame;
        let png = encode_rgb(&f.rgb, f.width(), f.height(), &job.path)?;
        write_atomic(&job.path, &png)?;
    }
    Ok(())
}

impl FrameWriter {
    /// Creates `dir` (and its parents) and starts the writer thread with a queue of `queue`
    /// frames (at least 1).
    pub fn new(dir: &Path, queue: usize) -> Result<FrameWriter> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io("creating folder", dir, e))?;
        let (tx, rx) = sync_channel(queue.max(1));
        let thread = std::thread::Builder::new()
            .name("followbot-frames".into())
            .spawn(move || run(rx))
            .map_err(|e| Error::io("starting the frame writer thread for", dir, e))?;
        Ok(FrameWriter {
            dir: dir.to_path_buf(),
            tx: Some(tx),
            thread: Some(thread),
            counts: FramesWritten::default(),
        })
    }

    /// The folder frames go to.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Frames queued so far, per stream.
    pub fn counts(&self) -> FramesWritten {
        self.counts
    }

    /// Queues `frame`'s RGB as the next frame of `stream`, blocking while the queue is full.
    /// Returns the path it will be written to, or the writer's first error if it has stopped.
    pub fn push(&mut self, stream: Stream, frame: &Frame) -> Result<PathBuf> {
        self.push_shared(stream, Arc::new(frame.clone()))
    }

    /// As [`FrameWriter::push`], sharing the frame with the writer thread instead of copying it.
    pub fn push_shared(&mut self, stream: Stream, frame: Arc<Frame>) -> Result<PathBuf> {
        let n = match stream {
            Stream::Camera => &mut self.counts.camera,
            Stream::Overview => &mut self.counts.overview,
        };
        let path = frame_path(&self.dir, stream, *n);
        let job = Job {
            path: path.clone(),
            frame,
        };
        let Some(tx) = &self.tx else {
            return Err(Error::io(
                "writing frames to",
                &self.dir,
                std::io::Error::other("frame writer finished"),
            ));
        };
        let sent = match tx.try_send(job) {
            Ok(()) => Ok(()),
            // Full: wait for room (this is the back-pressure on the simulation).
            Err(TrySendError::Full(job)) => tx.send(job).map_err(|_| ()),
            Err(TrySendError::Disconnected(_)) => Err(()),
        };
        match sent {
            Ok(()) => {
                *n += 1;
                Ok(path)
            }
            // The thread stopped: its error is the one to report.
            Err(()) => Err(self.join().err().unwrap_or_else(|| {
                Error::io(
                    "writing frames to",
                    &self.dir,
                    std::io::Error::other("frame writer stopped"),
                )
            })),
        }
    }

    fn join(&mut self) -> Result<()> {
        self.tx = None;
        match self.thread.take() {
            Some(t) => t.join().unwrap_or_else(|_| {
                Err(Error::io(
                    "writing frames to",
                    &self.dir,
                    std::io::Error::other("frame writer thread panicked"),
                ))
            }),
            None => Ok(()),
        }
    }

    /// Waits for every queued frame to be written; returns the counts or the first error.
    pub fn finish(mut self) -> Result<FramesWritten> {
        self.join()?;
        Ok(self.counts)
    }
}

impl Drop for FrameWriter {
    fn drop(&mut self) {
        // Dropped without finish(): still wait for the queued frames (errors go unreported,
        // which is why finish() exists).
        let _ = self.join();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_depth() {
        assert_eq!(
            frame_path(Path::new("f"), Stream::Overview, 12),
            Path::new("f/overview_000012.png")
        );
        assert_eq!(
            depth_to_mm(&[f32::INFINITY, 1.2345, 70.0, -1.0, f32::NAN]),
            vec![0, 1235, 65535, 0, 0]
        );
    }

    /// The AVX2 loop gives what the portable one gives, specials and every length's tail included.
    #[test]
    fn millimetres_the_same_either_way() {
        let mut values: Vec<f32> =
            vec![f32::INFINITY, f32::NEG_INFINITY, f32::NAN, -1.0, -0.0, 0.0];
        values.extend((0..5000).map(|i| i as f32 * 0.013_7 + 0.000_5));
        values.extend([0.0625, 65.5345, 65.536, 1e30, f32::MIN_POSITIVE, 1e-7]);
        for n in (0..40).chain([values.len()]) {
            let part = &values[..n];
            let portable = depth_to_mm_portable(part);
            assert_eq!(depth_to_mm(part), portable, "{n} values");
            #[cfg(target_arch = "x86_64")]
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: AVX2 is present.
                assert_eq!(unsafe { depth_to_mm_avx2(part) }, portable, "{n} values");
            }
        }
    }

    /// The add-a-half rounding equals libm's round for every f32 from 0 to 70 m (every
    /// 7th bit pattern) and at the exact halves (0.0625 m is 62.5 mm).
    #[test]
    fn millimetres_round_as_libm_does() {
        let reference = |d: f32| -> u16 {
            if d.is_finite() && d > 0.0 {
                (d as f64 * 1000.0).round().clamp(1.0, 65535.0) as u16
            } else {
                0
            }
        };
        let top = 70.0f32.to_bits();
        let mut bits = 0u32;
        while bits <= top {
            let d = f32::from_bits(bits);
            assert_eq!(mm_of(d), reference(d), "{d}");
            bits += 7;
        }
        for d in [0.0625f32, 0.0005, 1.0625, 65.5345, 1e30, -0.0, 0.0] {
            assert_eq!(mm_of(d), reference(d), "{d}");
        }
    }
}
