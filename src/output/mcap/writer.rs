//! The MCAP file, written on its own thread: the sink sends encoded messages and shared camera
//! frames over a bounded queue; this thread PNG-encodes the frames and writes every record.
//! The file is written under a hidden temporary name beside the target and renamed into place
//! only when the run finishes it; a writer dropped without finishing removes it.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;

use ::mcap::records::MessageHeader;

use super::schemas::{self, Topic};
use crate::error::{Error, Result};
use crate::output::frames::encode_rgb;
use crate::render::Frame;

/// What the writer thread is sent.
pub enum Job {
    /// A message already encoded, at simulated time `t` (ns).
    Message {
        /// Its channel.
        topic: Topic,
        /// Log and publish time, ns of simulated time.
        t: u64,
        /// The encoded message.
        data: Vec<u8>,
    },
    /// A camera frame: `/camera/image` (PNG), `/camera/calibration` and, when the frame has
    /// depth, `/camera/depth`.
    Frame {
        /// Capture time, s.
        t: f64,
        /// The pixels, shared with the other sinks.
        frame: Arc<Frame>,
    },
    /// Write the summary and rename the file into place.
    Finish,
}

/// The writer thread's handle.
pub struct McapWriter {
    path: PathBuf,
    tx: Option<SyncSender<Job>>,
    thread: Option<JoinHandle<Result<()>>>,
}

fn mcap_error(path: &Path, e: ::mcap::McapError) -> Error {
    Error::io("writing", path, std::io::Error::other(e))
}

/// The open file, its channels and their sequence numbers: the writer thread's state.
struct Open {
    path: PathBuf,
    tmp: PathBuf,
    out: ::mcap::Writer<BufWriter<File>>,
    channels: Vec<u16>,
    sequence: Vec<u32>,
    /// The camera messages' encoding buffer, kept from frame to frame.
    scratch: Vec<u8>,
}

impl Open {
    fn create(path: &Path) -> Result<Open> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            crate::output::log::create_dir(dir)?;
        }
        // The run files' scheme (issue 14): an exclusive temporary name, never followed
        // through a planted symlink.
        let tmp = crate::output::rundir::temp_path(path);
        let f = crate::output::rundir::create_exclusive(&tmp)
            .map_err(|e| Error::io("creating", &tmp, e))?;
        let opts = ::mcap::WriteOptions::new()
            .profile("")
            .library(concat!("followbot ", env!("CARGO_PKG_VERSION")))
            .compression(Some(::mcap::Compression::Lz4));
        let mut out = opts
            .create(BufWriter::with_capacity(1 << 20, f))
            .map_err(|e| mcap_error(path, e))?;
        let mut channels = Vec::with_capacity(Topic::ALL.len());
        for topic in Topic::ALL {
            let (name, encoding, data, msg) = topic.schema();
            let schema = out
                .add_schema(&name, &encoding, &data)
                .map_err(|e| mcap_error(path, e))?;
            let id = out
                .add_channel(schema, topic.name(), msg, &BTreeMap::new())
                .map_err(|e| mcap_error(path, e))?;
            channels.push(id);
        }
        Ok(Open {
            path: path.to_path_buf(),
            tmp,
            out,
            channels,
            sequence: vec![0; Topic::ALL.len()],
            scratch: Vec::new(),
        })
    }

    fn write(&mut self, topic: Topic, t: u64, data: &[u8]) -> Result<()> {
        let i = topic.index();
        let header = MessageHeader {
            channel_id: self.channels[i],
            sequence: self.sequence[i],
            log_time: t,
            publish_time: t,
        };
        self.sequence[i] += 1;
        self.out
            .write_to_known_channel(&header, data)
            .map_err(|e| mcap_error(&self.path, e))
    }

    fn frame(&mut self, t: f64, frame: &Frame) -> Result<()> {
        let ns = schemas::nanos(t);
        let png = encode_rgb(&frame.rgb, frame.width(), frame.height(), &self.path)?;
        let mut buf = std::mem::take(&mut self.scratch);
        schemas::encode_into(&schemas::png_image(t, png), &mut buf);
        self.write(Topic::Image, ns, &buf)?;
        schemas::encode_into(&schemas::calibration(t, &frame.intrinsics), &mut buf);
        self.write(Topic::Calibration, ns, &buf)?;
        if let Some(depth) = schemas::depth_image(t, frame) {
            schemas::encode_into(&depth, &mut buf);
            self.write(Topic::Depth, ns, &buf)?;
        }
        self.scratch = buf;
        Ok(())
    }

    fn commit(mut self) -> Result<()> {
        self.out.finish().map_err(|e| mcap_error(&self.path, e))?;
        crate::output::log::sync_and_rename(self.out.into_inner(), &self.tmp, &self.path)
    }
}

fn run(mut open: Open, rx: Receiver<Job>) -> Result<()> {
    let tmp = open.tmp.clone();
    let result = (|| {
        // Stops at the first error: returning drops the receiver, so the next send sees it.
        for job in rx {
            match job {
                Job::Message { topic, t, data } => open.write(topic, t, &data)?,
                Job::Frame { t, frame } => open.frame(t, &frame)?,
                Job::Finish => return open.commit().map(|()| true),
            }
        }
        Ok(false)
    })();
    match result {
        Ok(true) => Ok(()),
        // Dropped without finishing, or failed: leave no half-written file.
        other => {
            let _ = std::fs::remove_file(&tmp);
            other.map(|_| ())
        }
    }
}

impl McapWriter {
    /// Creates the file (under its temporary name), registers every channel and starts the
    /// writer thread with a queue of `queue` jobs.
    pub fn create(path: &Path, queue: usize) -> Result<McapWriter> {
        let open = Open::create(path)?;
        let (tx, rx) = sync_channel(queue.max(1));
        let thread = std::thread::Builder::new()
            .name("followbot-mcap".into())
            .spawn(move || run(open, rx))
            .map_err(|e| Error::io("starting the MCAP writer thread for", path, e))?;
        Ok(McapWriter {
            path: path.to_path_buf(),
            tx: Some(tx),
            thread: Some(thread),
        })
    }

    /// Queues a job, blocking while the queue is full (the back-pressure on the simulation);
    /// the writer's first error if it has stopped.
    pub fn send(&mut self, job: Job) -> Result<()> {
        let Some(tx) = &self.tx else {
            return Err(self.stopped("MCAP writer finished"));
        };
        let sent = match tx.try_send(job) {
            Ok(()) => Ok(()),
            Err(TrySendError::Full(job)) => tx.send(job).map_err(|_| ()),
            Err(TrySendError::Disconnected(_)) => Err(()),
        };
        match sent {
            Ok(()) => Ok(()),
            Err(()) => Err(self
                .join()
                .err()
                .unwrap_or_else(|| self.stopped("MCAP writer stopped"))),
        }
    }

    fn stopped(&self, why: &str) -> Error {
        Error::io(
            "writing",
            &self.path,
            std::io::Error::other(why.to_string()),
        )
    }

    fn join(&mut self) -> Result<()> {
        self.tx = None;
        match self.thread.take() {
            Some(t) => t
                .join()
                .unwrap_or_else(|_| Err(self.stopped("MCAP writer thread panicked"))),
            None => Ok(()),
        }
    }

    /// Writes what is queued, the summary, and renames the file into place; the writer's
    /// first error, if any.
    pub fn finish(&mut self) -> Result<()> {
        if self.tx.is_none() {
            // A send already failed and reported the thread's error.
            return Err(self.stopped("MCAP writer stopped after an earlier error"));
        }
        self.send(Job::Finish)?;
        self.join()
    }
}

impl Drop for McapWriter {
    fn drop(&mut self) {
        // Without finish(): the thread sees the queue closed and removes its temporary file.
        let _ = self.join();
    }
}

impl std::fmt::Debug for McapWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapWriter")
            .field("path", &self.path)
            .finish_non_exhaustive()
    }
}
