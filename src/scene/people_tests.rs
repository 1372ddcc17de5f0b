use super::*;
use crate::scene::load_str;
use std::path::Path;

fn load(text: &str) -> crate::Result<SceneDef> {
    load_str(text, Path::new("t.ron"))
}

#[test]
fn people_ids_roles_and_the_target_moved_into_human() {
    let s = load(
        r#"(name: "p",
            people: [
                (role: Bystander, start: (x: 3.0, y: 2.0, yaw_deg: 0.0)),
                (id: 7, role: Target, start: (x: 2.0, y: 0.0, yaw_deg: 0.0)),
                (start: (x: 3.0, y: -2.0, yaw_deg: 0.0)),
            ])"#,
    )
    .expect("loads");
    let h = s.human.as_ref().expect("the target moved to human");
    assert_eq!(h.id, Some(7));
    assert_eq!(s.people.len(), 2);
    let (t, by) = resolve(&s).expect("resolves");
    assert_eq!(t.and_then(|t| t.id), Some(7));
    let ids: Vec<_> = by.iter().map(|b| b.id).collect();
    assert_eq!(ids, vec![Some(1), Some(2)]);
    assert!(by.iter().all(|b| b.role == Some(Role::Bystander)));
    assert_eq!(target_id(&s), Some(7));
}

#[test]
fn two_targets_overlapping_starts_and_duplicate_ids_are_refused_with_the_field() {
    let two = load(
        r#"(name: "p", human: (start: (x: 2.0, y: 0.0, yaw_deg: 0.0)),
            people: [(role: Target, start: (x: 4.0, y: 0.0, yaw_deg: 0.0))])"#,
    )
    .expect_err("two targets");
    assert!(two.to_string().contains("people[0].role"), "{two}");
    let overlap = load(
        r#"(name: "p", human: (start: (x: 2.0, y: 0.0, yaw_deg: 0.0)),
            people: [(start: (x: 2.3, y: 0.0, yaw_deg: 0.0))])"#,
    )
    .expect_err("overlap");
    assert!(
        overlap.to_string().contains("people[0].start") && overlap.to_string().contains("human"),
        "{overlap}"
    );
    let dup = load(
        r#"(name: "p", human: (id: 3, start: (x: 2.0, y: 0.0, yaw_deg: 0.0)),
            people: [(id: 3, start: (x: 4.0, y: 0.0, yaw_deg: 0.0))])"#,
    )
    .expect_err("duplicate id");
    assert!(dup.to_string().contains("people[0].id"), "{dup}");
}

#[test]
fn a_crowd_is_drawn_clear_of_everything_and_the_same_for_the_same_seed() {
    let text = r#"(name: "c",
        obstacles: [Box(center: (0.0, 3.0), size: (2.0, 2.0, 1.0))],
        human: (start: (x: 2.0, y: 0.0, yaw_deg: 0.0)),
        crowd: (count: 40, area: ((-6.0, -6.0), (6.0, 6.0)), speed: (0.8, 1.4), seed: 3,
                look_alike: 0.25))"#;
    let s = load(text).expect("loads");
    let (t, a) = resolve(&s).expect("resolves");
    let (_, b) = resolve(&s).expect("resolves");
    assert_eq!(a, b, "same seed, same crowd");
    assert_eq!(a.len(), 40);
    let t = t.expect("target");
    let obstacle = Shape::obstacle(&s.obstacles[0]);
    let robot = Shape::robot(&s.robot);
    let mut all = vec![Shape::human(&t)];
    let mut looks = 0;
    for p in &a {
        let me = Shape::human(p);
        assert!(!me.overlaps(&obstacle) && !me.overlaps(&robot));
        assert!(all.iter().all(|o| !me.overlaps(o)), "{p:?}");
        all.push(me);
        assert!((0.8..=1.4).contains(&p.speed));
        assert!(matches!(&p.motion, MotionDef::Cycle(g) if g.len() == 4));
        if p.shirt_color == t.shirt_color {
            looks += 1;
        }
    }
    // A quarter of 40 on average; the draw gives some, and not all.
    assert!((3..=20).contains(&looks), "{looks} look-alikes");
    let other = load(&text.replace("seed: 3", "seed: 4")).expect("loads");
    assert_ne!(resolve(&other).expect("resolves").1, a);
}

#[test]
fn a_crowd_too_big_for_its_area_or_the_limit_is_an_error() {
    let full = load(r#"(name: "c", crowd: (count: 200, area: ((2.0, 2.0), (3.0, 3.0))))"#)
        .expect_err("too full");
    assert!(full.to_string().contains("crowd.count"), "{full}");
    let many = load(
        r#"(name: "c", world: (floor: (size: (200.0, 200.0))),
            crowd: (count: 1001, area: ((-90.0, -90.0), (90.0, 90.0))))"#,
    )
    .expect_err("over the limit");
    assert!(many.to_string().contains("at most 1000"), "{many}");
}
