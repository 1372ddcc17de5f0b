//! The tracker against hand-made candidates (odometry frame, the robot standing at the
//! origin facing +x; frames at 15 Hz).

use super::*;

const DT: f64 = 1.0 / 15.0;
const RED: [f64; 3] = [200.0, 20.0, 20.0];
/// The robot, seen from: the origin.
const O: (f64, f64) = (0.0, 0.0);

fn def() -> TrackerDef {
    TrackerDef::default()
}

fn person(x: f64, y: f64) -> Candidate {
    Candidate {
        x,
        y,
        width: Some(0.5),
        color: RED,
        pixels: 600,
    }
}

/// A small, repeatable position noise, within +-2 cm (the range's error on a whole shirt).
fn noise(k: usize) -> f64 {
    let h = (k as u64)
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((h >> 33) as f64 / (1u64 << 31) as f64 - 0.5) * 0.04
}

/// A tracker whose track stands at (2, 0) with a settled width (frames up to `t` = 4 DT).
fn settled(d: &TrackerDef) -> Tracker {
    let mut tr = Tracker::new(d);
    for k in 0..WIDTH_SETTLE {
        tr.update(k as f64 * DT, O, &[person(2.0, 0.0)]);
    }
    tr
}

fn kinds(tr: &mut Tracker) -> Vec<TrackEventKind> {
    let mut ev = Vec::new();
    tr.take_events(&mut ev);
    ev.into_iter().map(|e| e.kind).collect()
}

#[test]
fn the_first_frame_starts_track_one_on_the_largest_blob() {
    let mut tr = Tracker::new(&def());
    assert_eq!(tr.update(0.0, O, &[]), None);
    assert_eq!(tr.track_id(), None);
    let small = Candidate {
        pixels: 100,
        ..person(4.0, 1.0)
    };
    assert_eq!(tr.update(DT, O, &[small, person(2.0, 0.0)]), Some(1));
    assert_eq!(tr.track_id(), Some(1));
    assert_eq!(
        kinds(&mut tr),
        vec![TrackEventKind::Started {
            id: 1,
            x: 2.0,
            y: 0.0
        }]
    );
}

/// The target crosses the line of sight at x = 3 m walking +y; a look-alike walks -y at
/// x = 2.5 m, between it and the robot: at their closest (both at y = 0) they are 0.5 m apart,
/// and for the frames where the look-alike's bearing is within the bodies' half-widths the
/// target is hidden behind it (only the look-alike is a candidate). The target keeps id 1,
/// the look-alike is never chosen, and no track is lost or switched.
#[test]
fn the_target_keeps_its_id_while_a_look_alike_crosses_in_front() {
    let mut tr = Tracker::new(&def());
    let (mut hidden, mut chosen) = (0, 0);
    let mut closest = f64::INFINITY;
    for k in 0..75 {
        let t = k as f64 * DT;
        let target = person(3.0 + noise(2 * k), -2.0 + 1.0 * t + noise(2 * k + 1));
        // The look-alike enters the view after the track is made, at 1 s.
        let ly = 2.0 - 1.0 * t;
        let look = person(2.5 + noise(3 * k), ly);
        let mut cands = Vec::new();
        let in_view = t >= 1.0;
        let occluded = in_view && {
            let (bt, bl) = (target.y.atan2(target.x), look.y.atan2(look.x));
            (bt - bl).abs() < 0.25 / 3.0 + 0.25 / 2.5
        };
        if in_view {
            cands.push(look);
            closest = closest.min((target.x - look.x).hypot(target.y - look.y));
        }
        if !occluded {
            cands.push(target);
        }
        let got = tr.update(t, O, &cands);
        if occluded {
            hidden += 1;
            assert_eq!(
                got, None,
                "t = {t:.2}: the look-alike was taken while hidden"
            );
        } else {
            chosen += 1;
            assert_eq!(
                got,
                Some(cands.len() - 1),
                "t = {t:.2}: not the target ({cands:?}, track {:?})",
                tr.track()
            );
        }
        assert_eq!(tr.track_id(), Some(1), "t = {t:.2}");
    }
    assert!(
        hidden >= 3,
        "the crossing hides the target ({hidden} frames)"
    );
    assert!(chosen > 60);
    assert!((closest - 0.5).abs() < 0.05, "closest {closest}");
    let ev = kinds(&mut tr);
    assert!(
        !ev.iter().any(|k| matches!(
            k,
            TrackEventKind::Lost { .. } | TrackEventKind::Switched { .. }
        )),
        "{ev:?}"
    );
    assert!(ev.contains(&TrackEventKind::Coasting { id: 1 }), "{ev:?}");
}

/// Walking +x at 1 m/s, hidden for 1 s, then seen where the motion model puts them: the
/// track coasts (no target) and is recovered with the same id.
#[test]
fn a_one_second_occlusion_is_coasted_through_and_recovered() {
    let mut tr = Tracker::new(&def());
    let mut seen_after = None;
    for k in 0..60 {
        let t = k as f64 * DT;
        let hidden = (1.0..2.0).contains(&t);
        let c = person(2.0 + t + noise(k), 0.3 + noise(k + 100));
        let got = tr.update(
            t,
            O,
            if hidden {
                &[]
            } else {
                std::slice::from_ref(&c)
            },
        );
        if hidden {
            assert_eq!(got, None);
        } else {
            assert_eq!(got, Some(0), "t = {t:.2}");
            if t >= 2.0 && seen_after.is_none() {
                seen_after = Some(t);
            }
        }
        assert_eq!(tr.track_id(), Some(1));
    }
    let ev = kinds(&mut tr);
    let coasting = ev
        .iter()
        .filter(|k| matches!(k, TrackEventKind::Coasting { .. }))
        .count();
    assert_eq!(coasting, 1, "{ev:?}");
    let after = ev
        .iter()
        .find_map(|k| match k {
            TrackEventKind::Recovered { id: 1, after } => Some(*after),
            _ => None,
        })
        .expect("recovered");
    // Last seen at the frame before t = 1 s, seen again at the first frame from 2 s.
    let last = (1.0 / DT).ceil() * DT - DT;
    let again = seen_after.expect("seen after");
    assert!((after - (again - last)).abs() < 1e-9, "after {after}");
    assert!(after > 1.0);
    assert!(!ev.iter().any(|k| matches!(k, TrackEventKind::Lost { .. })));
    // Recovery took the blob as it was and the mean velocity over the gap (1 m/s in x).
    let s = tr.track().expect("a track");
    assert!((s.vx - 1.0).abs() < 0.1, "{s:?}");
}

/// The target vanishes; after the coast limit a look-alike appears where it was last seen:
/// the old track is lost and a new one replaces it, logged as a switch.
#[test]
fn a_look_alike_after_the_coast_limit_is_a_switch() {
    let d = def();
    let mut tr = Tracker::new(&d);
    let mut t = 0.0;
    for k in 0..15 {
        t = k as f64 * DT;
        assert_eq!(tr.update(t, O, &[person(2.0 + 0.5 * t, 0.0)]), Some(0));
    }
    let last = person(2.0 + 0.5 * t, 0.0);
    let vanished = t;
    // Hidden until just past the coast limit: coasting, no target.
    while t + DT - vanished <= d.coast {
        t += DT;
        assert_eq!(tr.update(t, O, &[]), None);
        assert_eq!(tr.track_id(), Some(1));
    }
    t += DT;
    assert_eq!(tr.update(t, O, &[last]), Some(0));
    assert_eq!(tr.track_id(), Some(2));
    let ev = kinds(&mut tr);
    let tail: Vec<_> = ev.iter().rev().take(3).rev().copied().collect();
    assert!(
        matches!(
            tail.as_slice(),
            [
                TrackEventKind::Lost { id: 1, coasted },
                TrackEventKind::Started { id: 2, .. },
                TrackEventKind::Switched { from: 1, to: 2 },
            ] if *coasted > d.coast
        ),
        "{ev:?}"
    );
}

/// A track lost with nothing in view switches when the next blob appears, frames later.
#[test]
fn a_switch_is_logged_when_a_blob_comes_after_the_loss() {
    let d = def();
    let mut tr = Tracker::new(&d);
    tr.update(0.0, O, &[person(2.0, 0.0)]);
    tr.update(d.coast + 0.1, O, &[]);
    assert_eq!(tr.track_id(), None);
    tr.update(d.coast + 0.5, O, &[person(5.0, 5.0)]);
    let ev = kinds(&mut tr);
    assert!(
        matches!(
            ev.as_slice(),
            [
                TrackEventKind::Started { id: 1, .. },
                TrackEventKind::Coasting { .. } | TrackEventKind::Lost { .. },
                ..,
                TrackEventKind::Switched { from: 1, to: 2 },
            ]
        ),
        "{ev:?}"
    );
}

/// The gate is `gate + gate_speed * unseen`: a blob 0.8 m from the prediction is refused
/// 0.1 s after the last match and taken once the gate has grown past it.
#[test]
fn the_gate_grows_with_the_time_unseen() {
    let d = def();
    let mut tr = Tracker::new(&d);
    tr.update(0.0, O, &[person(2.0, 0.0)]);
    assert_eq!(tr.gate_at(0.0), Some(d.gate));
    let g1 = tr.gate_at(1.0).expect("a track");
    assert!((g1 - (d.gate + d.gate_speed)).abs() < 1e-12);
    assert!(tr.gate_at(0.5).expect("a track") < g1);
    // The person stands (velocity 0): the prediction stays at (2, 0).
    let off = person(2.8, 0.0);
    assert_eq!(tr.update(0.1, O, &[off]), None);
    assert!(tr.cost(0.2, O, &off).is_none());
    let late = (0.8 - d.gate) / d.gate_speed + 0.05;
    assert!(late < d.coast);
    assert!(tr.cost(late, O, &off).is_some());
    assert_eq!(tr.update(late, O, &[off]), Some(0));
    assert_eq!(tr.track_id(), Some(1));
}

/// The gate is an ellipse about the prediction: `gate_at` along the line of sight from the
/// robot, wider across it by `gate_bearing` times the range (odometry's yaw wanders while
/// the robot turns, which moves a far target sideways).
#[test]
fn the_gate_is_wider_across_the_line_of_sight_the_farther() {
    let d = def();
    let mut tr = Tracker::new(&d);
    tr.update(0.0, O, &[person(4.0, 0.0)]);
    let (along, across) = tr.gates(DT, O).expect("a track");
    assert!((along - (d.gate + d.gate_speed * DT)).abs() < 1e-12);
    assert!((across - (along + d.gate_bearing * 4.0)).abs() < 1e-12);
    let sideways = person(4.0, 0.9 * across);
    let behind = person(4.0 + 1.1 * along, 0.0);
    assert!(tr.cost(DT, O, &sideways).is_some());
    assert!(tr.cost(DT, O, &behind).is_none());
    // Seen from elsewhere, the axes turn with the line of sight: from (4, -3) "sideways" is
    // along it.
    assert!(tr.cost(DT, (4.0, -3.0), &sideways).is_none());
    let e = tr.gated_error(DT, (4.0, -3.0), &sideways).expect("a track");
    let a = tr.gates(DT, (4.0, -3.0)).expect("a track").0;
    assert!((e - 0.9 * across / a).abs() < 1e-9, "{e}");
    // A near target gets less room across.
    let mut tr = Tracker::new(&d);
    tr.update(0.0, O, &[person(1.0, 0.0)]);
    assert!(tr.cost(DT, O, &person(1.0, 0.9 * across)).is_none());
}

/// At the predicted position, a blob too wide or of another red is refused; within the
/// tolerances it is taken. A narrower blob (the target partly hidden) is admissible, at a
/// cost, and does not teach the track its width.
#[test]
fn size_and_colour_outside_tolerance_are_refused() {
    let d = def();
    let mut tr = settled(&d);
    let t = WIDTH_SETTLE as f64 * DT;
    let wide = Candidate {
        width: Some(0.5 * d.size_ratio * 1.1),
        ..person(2.0, 0.0)
    };
    let other_red = Candidate {
        color: [RED[0] - d.color_tolerance * 1.1, RED[1], RED[2]],
        ..person(2.0, 0.0)
    };
    for c in [wide, other_red] {
        assert_eq!(tr.cost(t, O, &c), None, "{c:?}");
    }
    assert_eq!(tr.update(t, O, &[wide, other_red]), None);
    let ok = Candidate {
        width: Some(0.5 * d.size_ratio * 0.9),
        color: [RED[0] - d.color_tolerance * 0.9, RED[1], RED[2]],
        ..person(2.05, 0.0)
    };
    assert_eq!(tr.update(t + DT, O, &[wide, ok, other_red]), Some(1));

    let mut tr = settled(&d);
    let sliver = Candidate {
        width: Some(0.5 / d.size_ratio / 3.0),
        ..person(2.0, 0.0)
    };
    let whole = tr.cost(t, O, &person(2.0, 0.0)).expect("admissible");
    let cut = tr
        .cost(t, O, &sliver)
        .expect("a narrower blob is admissible");
    assert!((cut - whole - d.size_weight).abs() < 1e-12, "{cut} {whole}");
    for k in 0..10 {
        assert_eq!(tr.update(t + k as f64 * DT, O, &[sliver]), Some(0));
    }
    assert_eq!(tr.track().and_then(|s| s.width), Some(0.5));
}

/// A track begun on a sliver (a person stepping out from behind a wall) is not held to it:
/// until the width settles no blob is refused for size, and the width is their mean.
#[test]
fn a_track_begun_on_a_sliver_learns_the_whole_width() {
    let d = def();
    let mut tr = Tracker::new(&d);
    let sliver = Candidate {
        width: Some(0.1),
        ..person(2.0, 0.0)
    };
    tr.update(0.0, O, &[sliver]);
    for k in 1..WIDTH_SETTLE {
        assert_eq!(tr.update(k as f64 * DT, O, &[person(2.0, 0.0)]), Some(0));
    }
    let w = tr.track().and_then(|s| s.width).expect("a width");
    let mean = (0.1 + 0.5 * (WIDTH_SETTLE - 1) as f64) / WIDTH_SETTLE as f64;
    assert!((w - mean).abs() < 1e-12, "{w}");
    assert_eq!(tr.track_id(), Some(1));
}

/// A track started on a blob cut by the image's side has no width: it takes the first
/// whole blob's, and checks size from then on.
#[test]
fn a_blob_cut_by_the_image_side_has_no_width() {
    let d = def();
    let mut tr = Tracker::new(&d);
    let cut = Candidate {
        width: None,
        ..person(2.0, 0.0)
    };
    tr.update(0.0, O, &[cut]);
    assert_eq!(tr.track().and_then(|s| s.width), None);
    let wide = Candidate {
        width: Some(1.5),
        ..person(2.0, 0.0)
    };
    assert!(tr.cost(DT, O, &wide).is_some());
    tr.update(DT, O, &[person(2.0, 0.0)]);
    assert_eq!(tr.track().and_then(|s| s.width), Some(0.5));
    for k in 2..=WIDTH_SETTLE {
        tr.update(k as f64 * DT, O, &[person(2.0, 0.0)]);
    }
    let t = (WIDTH_SETTLE + 1) as f64 * DT;
    assert!(tr.cost(t, O, &wide).is_none());
    assert!(tr.cost(t, O, &cut).is_some());
}

/// Position decides between admissible candidates: a near blob a little off in colour and
/// size beats a far one that matches exactly.
#[test]
fn position_dominates_the_cost() {
    let mut tr = Tracker::new(&def());
    tr.update(0.0, O, &[person(2.0, 0.0)]);
    let near = Candidate {
        width: Some(0.7),
        color: [170.0, 40.0, 30.0],
        ..person(2.1, 0.0)
    };
    let far = person(1.75, 0.0);
    let (cn, cf) = (tr.cost(DT, O, &near), tr.cost(DT, O, &far));
    assert!(cn.expect("near admissible") < cf.expect("far admissible"));
    assert_eq!(tr.update(DT, O, &[far, near]), Some(1));
}

/// The velocity is learnt from the matches and clamped to `max_speed`.
#[test]
fn the_velocity_follows_the_walk_and_is_clamped() {
    let d = def();
    let mut tr = Tracker::new(&d);
    for k in 0..60 {
        let t = k as f64 * DT;
        tr.update(t, O, &[person(2.0 + 1.2 * t, 0.0)]);
    }
    let s = *tr.track().expect("a track");
    assert!((s.vx - 1.2).abs() < 0.05 && s.vy.abs() < 1e-9, "{s:?}");
    let mut tr = Tracker::new(&TrackerDef {
        gate: 100.0,
        ..d.clone()
    });
    tr.update(0.0, O, &[person(0.0, 0.0)]);
    tr.update(DT, O, &[person(50.0, 0.0)]);
    let s = tr.track().expect("a track");
    assert!(s.vx.hypot(s.vy) <= d.max_speed + 1e-9, "{s:?}");
}
