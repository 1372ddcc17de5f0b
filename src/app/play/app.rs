//! The event loop: winit's window events in, physics steps and window frames out.

use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;
use std::time::Instant;

use glam::Vec3;
use image::RgbImage;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

use super::compose;
use super::feed::{Feed, FeedSink};
use super::gamepad::Pads;
use super::input::{DEAD_ZONE, Keys, stick_velocity};
use super::pacing::Pacer;
use super::present::Presenter;
use super::record::{Recording, Script};
use super::reload::{POLL_EVERY_FRAMES, Reloader};
use super::view::{ViewKind, ViewState, project};
use super::{PlayOptions, PlaySummary, no_display, play_scene};
use crate::render::{Gpu, Overview};
use crate::scene::SceneDef;
use crate::sim::{RunOptions, Sim};
use crate::vision::red::PixelRule;
use crate::{Error, Result};

/// Horizontal field of view of the window's cameras, degrees.
pub const VIEW_HFOV_DEG: f64 = 70.0;

/// Opens the window and plays `scene` until the window closes or `--exit-after`.
pub fn run(opts: &PlayOptions, scene: &SceneDef, script: Option<Script>) -> Result<PlaySummary> {
    let event_loop = EventLoop::new().map_err(|e| no_display(&e.to_string()))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let gpu = Gpu::with_display(opts.backend, Box::new(event_loop.owned_display_handle()))?;
    let played = play_scene(scene, opts.exit_after);
    let view_scene = view_of(&played, opts.size);
    let mut app = App::new(opts, &played, &view_scene, &gpu, script)?;
    let started = Instant::now();
    let ran = event_loop
        .run_app(&mut app)
        .map_err(|e| Error::Window(format!("the event loop failed: {e}")));
    app.wall = started.elapsed().as_secs_f64();
    app.finish(ran)
}

/// The keys, at the bottom of the window.
pub const HELP: &str = "WASD/arrows walk  Shift run  P pause  N step  +/- speed  R reset  F12 shot  Tab camera  M mask  Esc quit";

/// The scene the window's own camera draws: the played scene with an overview of `size`.
fn view_of(played: &SceneDef, size: (u32, u32)) -> SceneDef {
    let mut v = played.clone();
    v.overview.width = size.0;
    v.overview.height = size.1;
    v.overview.hfov_deg = VIEW_HFOV_DEG;
    v.overview.draw_paths = true;
    v
}

struct App<'a> {
    opts: &'a PlayOptions,
    scene: &'a SceneDef,
    view_scene: &'a SceneDef,
    gpu: &'a Gpu,
    script: Option<Script>,
    /// The session's run (`None` only while a reset swaps it).
    sim: Option<Sim<'a>>,
    feed: Rc<RefCell<Feed>>,
    recording: Recording,
    window: Option<Arc<Window>>,
    presenter: Option<Presenter>,
    overview: Option<Overview>,
    view: ViewState,
    pacer: Pacer,
    keys: Keys,
    mask: bool,
    drag: Option<(f64, f64)>,
    cursor: (f64, f64),
    started: Instant,
    last_frame: Option<f64>,
    frame_times: Vec<f64>,
    picture: Option<RgbImage>,
    rgba: Vec<u8>,
    screenshots: u32,
    error: Option<Error>,
    wall: f64,
    pads: Pads,
    /// The pad's left stick and run button this frame.
    pad: Option<(f64, f64, bool)>,
    reloader: Option<Reloader>,
    reload_error: Option<String>,
    frames: u64,
}

fn new_sim<'a>(
    scene: &'a SceneDef,
    gpu: &'a Gpu,
    out: Option<&Path>,
) -> Result<(Sim<'a>, Rc<RefCell<Feed>>)> {
    let feed = Rc::new(RefCell::new(Feed::default()));
    let opts = RunOptions {
        out: out.map(Path::to_path_buf),
        ..RunOptions::default()
    };
    let sim = Sim::with_sinks(
        scene,
        Some(gpu),
        &opts,
        vec![Box::new(FeedSink(feed.clone()))],
    )?;
    Ok((sim, feed))
}

impl<'a> App<'a> {
    fn new(
        opts: &'a PlayOptions,
        scene: &'a SceneDef,
        view_scene: &'a SceneDef,
        gpu: &'a Gpu,
        script: Option<Script>,
    ) -> Result<App<'a>> {
        let (sim, feed) = new_sim(scene, gpu, opts.out.as_deref())?;
        let mut pacer = Pacer::new(scene.sim.dt);
        pacer.set_speed(opts.speed);
        Ok(App {
            opts,
            scene,
            view_scene,
            gpu,
            script,
            sim: Some(sim),
            feed,
            recording: Recording::default(),
            window: None,
            presenter: None,
            overview: None,
            view: ViewState::new(opts.camera, scene.world.floor.size),
            pacer,
            keys: Keys::default(),
            mask: false,
            drag: None,
            cursor: (0.0, 0.0),
            started: Instant::now(),
            last_frame: None,
            frame_times: Vec::new(),
            picture: None,
            rgba: Vec::new(),
            screenshots: 0,
            error: None,
            wall: 0.0,
            pads: Pads::open(),
            pad: None,
            reloader: opts.scene.as_deref().map(Reloader::new),
            reload_error: None,
            frames: 0,
        })
    }

    fn fail(&mut self, el: &ActiveEventLoop, e: Error) {
        self.error.get_or_insert(e);
        el.exit();
    }

    /// `R`: the scene from the start (the recording too).
    fn reset(&mut self) -> Result<()> {
        // The old session's files are closed (renamed into place) before the new session
        // opens its own under the same names.
        if let Some(old) = self.sim.take() {
            old.close(Ok(()))?;
        }
        let (sim, feed) = new_sim(self.scene, self.gpu, self.opts.out.as_deref())?;
        self.sim = Some(sim);
        self.feed = feed;
        self.recording = Recording::default();
        self.view.chase_yaw = None;
        Ok(())
    }

    /// Every few frames: the scene file again when it changed. A good edit restarts the
    /// session on it; a bad one is shown on the panel and the last good scene stays.
    fn reload(&mut self) -> Result<()> {
        self.frames += 1;
        if !self.frames.is_multiple_of(POLL_EVERY_FRAMES) {
            return Ok(());
        }
        let Some(loaded) = self.reloader.as_mut().and_then(Reloader::poll) else {
            return Ok(());
        };
        match loaded {
            Ok(scene) => {
                // The run borrows its scene for the window's lifetime: each reload's scene is
                // kept (a few kilobytes a save) until the window closes.
                let played: &'a SceneDef =
                    Box::leak(Box::new(play_scene(&scene, self.opts.exit_after)));
                let size = self
                    .presenter
                    .as_ref()
                    .map_or(self.opts.size, Presenter::size);
                let view: &'a SceneDef = Box::leak(Box::new(view_of(played, size)));
                self.scene = played;
                self.view_scene = view;
                self.reset()?;
                if self.overview.is_some() {
                    self.overview = Some(Overview::new(self.gpu, view)?);
                }
                self.reload_error = None;
            }
            Err(e) => self.reload_error = Some(e.to_string()),
        }
        Ok(())
    }

    fn key(&mut self, el: &ActiveEventLoop, code: KeyCode, pressed: bool) {
        match code {
            KeyCode::KeyW | KeyCode::ArrowUp => self.keys.forward = pressed,
            KeyCode::KeyS | KeyCode::ArrowDown => self.keys.back = pressed,
            KeyCode::KeyA | KeyCode::ArrowLeft => self.keys.left = pressed,
            KeyCode::KeyD | KeyCode::ArrowRight => self.keys.right = pressed,
            KeyCode::ShiftLeft | KeyCode::ShiftRight => self.keys.run = pressed,
            _ if !pressed => {}
            KeyCode::KeyP => self.pacer.toggle_pause(),
            KeyCode::KeyN => self.pacer.step_once(),
            KeyCode::Equal | KeyCode::NumpadAdd => self.pacer.faster(),
            KeyCode::Minus | KeyCode::NumpadSubtract => self.pacer.slower(),
            KeyCode::Tab => self.view.cycle(),
            KeyCode::KeyM => self.mask = !self.mask,
            KeyCode::KeyR => {
                if let Err(e) = self.reset() {
                    self.fail(el, e);
                }
            }
            KeyCode::F12 => {
                self.screenshots += 1;
                let p = PathBuf::from(format!("followbot-play-{:03}.png", self.screenshots));
                if let Err(e) = self.save_picture(&p) {
                    self.fail(el, e);
                }
            }
            KeyCode::Escape => el.exit(),
            _ => {}
        }
    }

    fn save_picture(&self, path: &Path) -> Result<()> {
        match &self.picture {
            Some(p) => crate::output::plot::save_png(p, path),
            None => Err(Error::Window(format!(
                "no frame drawn yet to save as {}",
                path.display()
            ))),
        }
    }

    /// The person's velocity for the step starting now: the keyboard's when a direction key
    /// is held, else a gamepad's stick out of its dead zone, else the script's (world
    /// directions).
    fn drive_velocity(&self) -> (f64, f64) {
        let held = Keys {
            run: false,
            ..self.keys
        } != Keys::default();
        if held {
            return self.keys.velocity(self.view.forward_yaw());
        }
        if let Some((x, y, run)) = self.pad
            && x.hypot(y) > DEAD_ZONE
        {
            return stick_velocity(x, y, run, self.view.forward_yaw());
        }
        match &self.script {
            Some(s) => s.keys_at(self.time()).velocity(std::f64::consts::FRAC_PI_2),
            None => (0.0, 0.0),
        }
    }

    /// Simulated time, s.
    fn time(&self) -> f64 {
        self.sim.as_ref().map_or(0.0, Sim::time)
    }

    /// Runs `n` physics steps; true when the session is over.
    fn step(&mut self, n: u64) -> Result<bool> {
        for _ in 0..n {
            let (vx, vy) = self.drive_velocity();
            let Some(sim) = self.sim.as_mut() else {
                return Ok(true);
            };
            if sim.done() {
                return Ok(true);
            }
            let t = sim.time();
            if let Some(h) = sim.world.human_mut() {
                h.drive(vx, vy);
            }
            self.recording.drive(t, vx, vy);
            sim.tick()?;
        }
        Ok(self.sim.as_ref().is_none_or(Sim::done))
    }

    /// One window frame: the steps due, the view drawn, composed and shown.
    fn frame(&mut self) -> Result<bool> {
        let now = self.started.elapsed().as_secs_f64();
        let dt_wall = self.last_frame.map(|l| now - l).unwrap_or(0.0);
        if let Some(l) = self.last_frame {
            self.frame_times.push(now - l);
        }
        self.last_frame = Some(now);
        self.reload()?;
        self.pad = self.pads.poll();
        let n = self.pacer.steps_for_frame(now);
        let over = self.step(n)?;
        let (true, Some(overview)) = (self.presenter.is_some(), self.overview.as_mut()) else {
            return Ok(over);
        };
        let Some(sim) = self.sim.as_ref() else {
            return Ok(true);
        };
        let world = &sim.world;
        let rp = world.robot_pose();
        let person = world.human().map(|h| {
            let (x, y) = h.position();
            (x, y, h.heading())
        });
        overview.def.mode = self.view.mode((rp.x, rp.y, rp.yaw), person, dt_wall);
        let feed = self.feed.borrow();
        let frame = overview.render(
            self.gpu,
            world,
            feed.human_path.points(),
            feed.robot_path.points(),
        )?;
        let (eye, target, up) = overview.eye(world);
        let k = overview.intrinsics();
        let mut img = compose::from_frame(frame)
            .ok_or_else(|| Error::Window("the view's frame has the wrong size".into()))?;
        // The follower's beliefs, odometry frame, marked in the world.
        let origin = sim.odom_origin();
        let mark = |img: &mut RgbImage, p: Option<(f64, f64)>, c| {
            if let Some((x, y)) = p {
                let (wx, wy) = origin.transform_point(x, y);
                let at = Vec3::new(wx as f32, wy as f32, 0.05);
                if let Some(px) = project(&k, eye, target, up, at) {
                    compose::marker(img, px, c);
                }
            }
        };
        let status = feed.tick.map(|t| t.status);
        mark(&mut img, status.and_then(|s| s.dummy_point), compose::DUMMY);
        mark(
            &mut img,
            status.and_then(|s| s.last_seen),
            compose::LAST_SEEN,
        );
        let right = i64::from(img.width()) - 12;
        if let Some((cam, det)) = &feed.camera {
            let rule = PixelRule::from_def(&self.scene.vision);
            let mask = self.mask.then_some(&rule);
            compose::inset(&mut img, cam, det.as_ref(), mask, (right, 12));
        }
        let lines = self.panel_lines(&feed, now);
        drop(feed);
        compose::panel(&mut img, (12, 12), &lines);
        compose::help(&mut img, HELP);
        compose::to_rgba(&img, &mut self.rgba);
        if let Some(p) = self.presenter.as_mut() {
            p.present(self.gpu, &self.rgba, img.width(), img.height())?;
        }
        self.picture = Some(img);
        let exit = self
            .opts
            .exit_after
            .is_some_and(|t| self.time() >= t - self.scene.sim.dt / 2.0);
        Ok(over || exit)
    }

    fn panel_lines(&self, feed: &Feed, now: f64) -> Vec<String> {
        let mut l = Vec::new();
        let speed = if self.pacer.paused() {
            "paused".to_string()
        } else {
            format!("x{}", self.pacer.speed())
        };
        let fps = if self.frame_times.is_empty() {
            0.0
        } else {
            let recent = &self.frame_times[self.frame_times.len().saturating_sub(30)..];
            recent.len() as f64 / recent.iter().sum::<f64>().max(1e-9)
        };
        l.push(format!(
            "t {:.1} s  {speed}  {:.0} fps  view {}  wall {:.0} s",
            self.time(),
            fps,
            self.view.kind.name(),
            now
        ));
        match feed.tick {
            Some(t) => {
                l.push(format!("state {}", t.state));
                // The target estimate is in the odometry frame: D and theta from the robot's
                // odometry pose, theta counter-clockwise (the paper's sign is the mirror).
                match t
                    .status
                    .target
                    .map(|(x, y)| t.odom.inverse_transform_point(x, y))
                {
                    Some((x, y)) => l.push(format!(
                        "D {:.2} m  theta {:.1} deg",
                        x.hypot(y),
                        y.atan2(x).to_degrees()
                    )),
                    None => l.push("D -  theta -".into()),
                }
                l.push(format!("v {:.2} m/s  w {:.2} rad/s", t.cmd.v, t.cmd.w));
            }
            None => l.push("state -".into()),
        }
        l.push(format!("collisions {}", feed.collisions));
        if let Some(e) = &feed.last_event {
            l.push(e.clone());
        }
        if let Some(e) = &self.reload_error {
            l.push("the scene file has an error; still playing the last good scene:".into());
            l.push(e.clone());
        }
        l
    }

    fn finish(mut self, ran: Result<()>) -> Result<PlaySummary> {
        let mut first = self.error.take().or(ran.err());
        if first.is_none()
            && let Some(p) = &self.opts.screenshot
            && let Err(e) = self.save_picture(p)
        {
            first = Some(e);
        }
        let Some(sim) = self.sim.take() else {
            return Err(first.unwrap_or_else(|| Error::Window("the session was lost".into())));
        };
        let steps = sim.world.steps;
        if first.is_none()
            && let Some(p) = &self.opts.record
            && let Err(e) = self.recording.write(self.scene, steps, p)
        {
            first = Some(e);
        }
        let world = &sim.world;
        let robot = world.robot_pose();
        let person = world.human_position();
        let collisions = self.feed.borrow().collisions;
        let sim_seconds = world.time;
        let adapter = self.gpu.adapter_name().to_string();
        let size = self.presenter.as_ref().map(|p| p.size()).unwrap_or((0, 0));
        let closed = sim.close(Ok(()));
        if let Some(e) = first {
            return Err(e);
        }
        closed?;
        let mut times = self.frame_times;
        times.sort_by(f64::total_cmp);
        let median_fps = match times.get(times.len() / 2) {
            Some(&t) if t > 0.0 => 1.0 / t,
            _ => 0.0,
        };
        Ok(PlaySummary {
            sim_seconds,
            steps,
            frames: times.len() as u64 + u64::from(self.last_frame.is_some()),
            wall_seconds: self.wall,
            median_fps,
            real_time_factor: if self.wall > 0.0 {
                sim_seconds / self.wall
            } else {
                0.0
            },
            robot,
            person,
            collisions,
            adapter,
            size,
        })
    }
}

impl ApplicationHandler for App<'_> {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let (w, h) = self.opts.size;
        let attrs = Window::default_attributes()
            .with_title("followbot play")
            .with_inner_size(winit::dpi::PhysicalSize::new(w, h));
        let made = el
            .create_window(attrs)
            .map_err(|e| Error::Window(format!("cannot open a window: {e}")))
            .map(Arc::new)
            .and_then(|win| {
                let p = Presenter::new(self.gpu, win.clone())?;
                Ok((win, p))
            })
            .and_then(|(win, p)| {
                let o = Overview::new(self.gpu, self.view_scene)?;
                Ok((win, p, o))
            });
        match made {
            Ok((win, p, o)) => {
                win.request_redraw();
                self.window = Some(win);
                self.presenter = Some(p);
                self.overview = Some(o);
            }
            Err(e) => self.fail(el, e),
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => el.exit(),
            WindowEvent::KeyboardInput { event, .. } => {
                if let PhysicalKey::Code(code) = event.physical_key
                    && !event.repeat
                {
                    self.key(el, code, event.state == ElementState::Pressed);
                }
            }
            WindowEvent::Resized(size) => {
                if size.width == 0 || size.height == 0 {
                    return;
                }
                if let Some(p) = self.presenter.as_mut() {
                    p.resize(self.gpu, size.width, size.height);
                }
                // The view is drawn at the window's size.
                let mut s = self.view_scene.clone();
                s.overview.width = size.width.clamp(64, 4096);
                s.overview.height = size.height.clamp(64, 4096);
                match Overview::new(self.gpu, &s) {
                    Ok(o) => self.overview = Some(o),
                    Err(e) => self.fail(el, e),
                }
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => {
                self.drag = (state == ElementState::Pressed).then_some(self.cursor);
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor = (position.x, position.y);
                if let Some((x, y)) = self.drag {
                    if self.view.kind == ViewKind::Orbit {
                        self.view.drag(position.x - x, position.y - y);
                    }
                    self.drag = Some(self.cursor);
                }
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => f64::from(y),
                    MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
                self.view.zoom(lines);
            }
            WindowEvent::RedrawRequested => match self.frame() {
                Ok(true) => el.exit(),
                Ok(false) => {
                    if let Some(w) = &self.window {
                        w.request_redraw();
                    }
                }
                Err(e) => self.fail(el, e),
            },
            _ => {}
        }
    }
}
