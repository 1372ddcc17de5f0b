//! The layers hold: every `src/**/*.rs` file (but `main.rs`) imports only from its own layer
//! or below, and no two files of one module import each other.
//!
//! The layers, bottom up (ARCHITECTURE.md draws them):
//!
//! | layer | modules | |
//! |---|---|---|
//! | 0 | `geom`, `types`, `error` | plain data and geometry |
//! | 1 | `scene` | the scene model |
//! | 2 | `world` | the physics world |
//! | 3 | `sensors`, `vision`, `control` | apart: none of the three imports another |
//! | 4 | `render` | |
//! | 5 | `output` | |
//! | 6 | `sim` | |
//! | 7 | `app`, `bench`, `suite`, `cli` | the application |
//!
//! An import is any path that starts `crate::` (grouped ones, `use crate::{a, b::c}`, count
//! each member) or climbs with `super::`, in code (comments and string literals are blanked
//! first), test modules included. `crate::Error` and the like are resolved through the
//! re-exports of `lib.rs`. A module missing from the table fails the test: place it first.
//!
//! A file loop is two files of one top module each importing the other; a file and the module
//! file that holds it (`world/mod.rs` and `world/build.rs`, `output/plot.rs` and
//! `output/plot/layout.rs`) are one module and not a loop.

use std::collections::BTreeMap;
use std::path::Path;

#[path = "common/layers_check.rs"]
mod layers_check;
use layers_check::{Source, check, lib_reexports, module_of, read_sources};

/// Layer of each top module of `src/`.
const LAYERS: &[(&str, u32)] = &[
    ("geom", 0),
    ("types", 0),
    ("error", 0),
    ("scene", 1),
    ("world", 2),
    ("sensors", 3),
    ("vision", 3),
    ("control", 3),
    ("render", 4),
    ("output", 5),
    ("sim", 6),
    ("app", 7),
    ("cli", 7),
];

/// Layers whose modules stand apart: sensors, vision and control each see only the layers
/// below them.
const APART: &[u32] = &[3];

/// Known violations that are not fixed yet, each (file, imported top module); an entry that no
/// longer matches fails the test, so the list cannot go stale. Empty: every command lives in
/// `src/app/` (issue 13).
const ALLOWED: &[(&str, &str)] = &[];

/// Files of the binary, not the library: they sit above every layer with `main.rs`.
const BINARY_ONLY: &[&str] = &["src/stdio.rs", "src/play_cmd.rs"];

#[test]
fn imports_run_down_the_layers_and_files_do_not_loop() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let src = root.join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).expect("src/lib.rs");
    // The binary's own modules (main.rs's `mod stdio` and `mod play_cmd`) are at the top with
    // main.rs; their `crate::` is the binary's, not the library's.
    let sources: Vec<Source> = read_sources(&src)
        .into_iter()
        .filter(|s| !BINARY_ONLY.contains(&s.file.as_str()))
        .collect();
    assert!(sources.len() > 40, "only {} files read", sources.len());
    let bad = check(&sources, &lib_reexports(&lib), ALLOWED);
    assert!(bad.is_empty(), "layer violations:\n{}", bad.join("\n"));
}

fn synthetic(files: &[(&str, &str)]) -> Vec<Source> {
    files
        .iter()
        .map(|(f, text)| Source {
            file: f.to_string(),
            module: module_of(Path::new(f.trim_start_matches("src/"))),
            text: text.to_string(),
        })
        .collect()
}

fn lib_names() -> BTreeMap<String, String> {
    lib_reexports("pub mod error;\npub use error::{Error, Result};\n")
}

#[test]
fn checker_finds_an_upward_import_with_file_line_and_layers() {
    let s = synthetic(&[(
        "src/world/x.rs",
        "//! doc\nuse crate::geom::Pose2;\nuse crate::render::Camera;\n",
    )]);
    let bad = check(&s, &lib_names(), &[]);
    assert_eq!(
        bad,
        ["src/world/x.rs:3: world (layer 2) imports render (layer 4), a higher layer"]
    );
}

#[test]
fn checker_reads_groups_paths_in_code_and_climbing_supers() {
    let text = r#####"
use crate::{geom::Pose2, types::{Frame, Intrinsics}, Result};
// crate::sim in a comment is not an import
/* nor crate::sim here */
const S: &str = "crate::sim::Sim";
const R: &str = r#"crate::app"#;
fn f(x: &crate::sim::Sim) -> char { let _ = '"'; 'x' }
use crate::{
    scene::SceneDef,
    output::{log, plot},
};
mod tests {
    use super::super::super::app::Bench;
}
"#####;
    let s = synthetic(&[("src/control/x.rs", text)]);
    let bad = check(&s, &lib_names(), &[]);
    assert_eq!(
        bad,
        [
            "src/control/x.rs:7: control (layer 3) imports sim (layer 6), a higher layer",
            "src/control/x.rs:10: control (layer 3) imports output (layer 5), a higher layer",
            "src/control/x.rs:13: control (layer 3) imports app (layer 7), a higher layer",
        ]
    );
}

#[test]
fn checker_keeps_sensors_vision_and_control_apart() {
    let s = synthetic(&[("src/control/x.rs", "use crate::vision::Detection;\n")]);
    let bad = check(&s, &lib_names(), &[]);
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(
        bad[0].contains("control (layer 3) imports vision (layer 3)"),
        "{bad:?}"
    );
}

#[test]
fn checker_finds_a_file_loop_but_not_a_module_and_its_files() {
    let s = synthetic(&[
        ("src/output/mod.rs", "pub mod a;\npub mod b;\nuse a::X;\n"),
        ("src/output/a.rs", "use super::b::Y;\npub struct X;\n"),
        (
            "src/output/b.rs",
            "pub struct Y;\nuse crate::output::a::X;\nuse super::Z;\n",
        ),
    ]);
    let bad = check(&s, &lib_names(), &[]);
    assert_eq!(
        bad,
        [
            "file loop: src/output/a.rs:1 imports src/output/b.rs, and src/output/b.rs:2 imports src/output/a.rs"
        ]
    );
}

#[test]
fn checker_allow_list_passes_its_entry_and_fails_when_stale() {
    let s = synthetic(&[(
        "src/render/at_pose.rs",
        "use crate::output::write_atomic;\n",
    )]);
    let allowed = [
        ("src/render/at_pose.rs", "output"),
        ("src/render/gone.rs", "sim"),
    ];
    let bad = check(&s, &lib_names(), &allowed);
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(bad[0].contains("\"src/render/gone.rs\""), "{bad:?}");
}

#[test]
fn checker_names_a_module_missing_from_the_table() {
    let s = synthetic(&[("src/window/mod.rs", "use crate::sim::Sim;\n")]);
    let bad = check(&s, &lib_names(), &[]);
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(
        bad[0].contains("`window` is not in the layer table"),
        "{bad:?}"
    );
}
