//! The demo's skeleton (`[skeleton]` in `testdata/demo/pipeline.toml`) against its known
//! truth: the analytic horizon `top_A` of `georibbon::demo`, whose eastern syncline
//! crops out on both limbs, skinned from its traces, ribbons and the true trough line.
//!
//! # The thresholds
//! Each rib is exact at three points: its two ends lie on the draped traces (on the
//! horizon to within the DEM's interpolation, < 3 m) and its middle passes through the
//! true trough (`depth_line.csv`, from the model). Between them it is a C2 spline leaving
//! each limb along its ribbon's dip, while the true profile is a sheared cosine (shear
//! 1.1, amplitude 800 m) with one limb steep to overturned: nearly flat for some hundreds
//! of metres around the trough, then bending up sharply. The spline cuts that corner, so
//! the error is a shape error of the rib model, largest on the flanks between the trough
//! and the limbs, and near zero at the ends and the trough. The demo's ribs reach up to
//! ~500 m below their lower end across 1.5-3 km. Measured (debug build, 23 ribs): median
//! 6.4 m, p90 63 m, max 153 m for the DSI surface, and the same (6.3 / 64 / 153 m) for
//! the lofted skin before DSI, so neither DSI nor station noise contributes much. Hence:
//! - median below **10 m**: most of the surface is near the ribs' exact points, where
//!   only the ribbons' dip noise (a few degrees over a few hundred metres) and the
//!   3 m trace error count;
//! - 90th percentile below **80 m** and maximum below **200 m**: the corner the spline
//!   cuts, about 12% and 30% of the deepest rib; they guard against the skin getting
//!   worse (a wrong depth line, the wrong limb pairing, a rib through the anticline);
//! - the same surface is far from the next horizon, `top_B` (350 m below `top_A`):
//!   its median distance exceeds ten times the 10 m median bound (the control: the
//!   thresholds do not pass for any horizon-like surface nearby).
//!
//! Every triangle must face the way-up side (its normal's dot product with the model's
//! gradient positive): the skin is built to, and the demo has no plane where the ribs
//! cross.
//!
//! The axis is `auto` in the demo: the π-axis of the ribbons' normals. The model's axis
//! is 207.15/22.53 (trend/plunge; the shear turns it off the 180° plunge direction). The
//! normals carry the station noise (dip sd 2°, dip direction sd 3°), correlated along
//! each trace by the interpolation, so it is not averaged away; the estimate must be
//! within **3°** (measured 1.4°).

mod common;

use common::percentile;
use georibbon::demo::{DemoModel, HORIZON_NAMES};
use georibbon::pipeline::{self, Model, NoProgress};
use georibbon::skeleton::Axis;
use glam::DVec3;

fn demo_model() -> Model {
    let base = common::demo_dir();
    let mut cfg = pipeline::Config::from_path(&base.join("pipeline.toml")).unwrap();
    cfg.resolve_paths(&base);
    pipeline::build(&cfg, &mut NoProgress).unwrap()
}

fn horizon(name: &str) -> usize {
    HORIZON_NAMES.iter().position(|h| *h == name).unwrap()
}

/// Distance of every vertex of `points` to horizon `h` (a vertex where the Newton walk
/// does not converge counts as infinitely far).
fn distances(truth: &DemoModel, h: usize, points: &[DVec3]) -> Vec<f64> {
    points
        .iter()
        .map(|p| {
            truth
                .fold
                .distance_to_horizon(h, *p)
                .unwrap_or(f64::INFINITY)
        })
        .collect()
}

#[test]
fn demo_skeleton_surface_lies_on_the_true_horizon() {
    let model = demo_model();
    let truth = DemoModel::default();
    let sk = model.skeleton.as_ref().expect("the demo has a [skeleton]");
    assert_eq!(sk.horizon.as_deref(), Some("top_A"));
    let h = horizon("top_A");
    assert_eq!(h, truth.skeleton_horizon);
    let ribs = sk.skeleton.ribs.len();
    assert!(
        ribs >= 15,
        "{ribs} ribs: the syncline should be ribbed along its length"
    );

    let d = distances(&truth, h, &sk.surface.points);
    let (med, p90, max) = (
        percentile(&d, 0.5),
        percentile(&d, 0.9),
        percentile(&d, 1.0),
    );
    let raw = distances(&truth, h, &sk.skeleton.skin.points);
    let (raw_med, raw_p90, raw_max) = (
        percentile(&raw, 0.5),
        percentile(&raw, 0.9),
        percentile(&raw, 1.0),
    );
    // The depth scale: how far each rib reaches below its lower end.
    let depth = sk
        .skeleton
        .ribs
        .iter()
        .map(|r| {
            let top = r.points[0].z.min(r.points[r.points.len() - 1].z);
            let bottom = r.points.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
            top - bottom
        })
        .fold(0.0, f64::max);
    // Where the worst vertex lies.
    let worst = (0..d.len()).max_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap();
    eprintln!(
        "deepest rib {depth:.0} m; worst vertex {:?}",
        sk.surface.points[worst]
    );
    eprintln!(
        "top_A skeleton: {ribs} ribs, {} vertices, {} triangles; DSI surface median {med:.2} m, \
         p90 {p90:.2} m, max {max:.2} m; lofted skin median {raw_med:.2} m, p90 {raw_p90:.2} m, \
         max {raw_max:.2} m",
        sk.surface.points.len(),
        sk.surface.triangles.len()
    );
    assert!(med < MED, "median distance {med} m to top_A");
    assert!(p90 < P90, "90th percentile distance {p90} m to top_A");
    assert!(max < MAX, "largest distance {max} m to top_A");

    // The control: the same surface is far from the next horizon (top_B, 350 m below
    // top_A at the fold's reference line), so the thresholds cannot pass by accident.
    let other = distances(&truth, horizon("top_B"), &sk.surface.points);
    let other_med = percentile(&other, 0.5);
    eprintln!("median distance to top_B {other_med:.1} m");
    assert!(
        other_med > 10.0 * MED,
        "median distance to top_B is only {other_med} m"
    );
}

#[test]
fn demo_skeleton_surface_faces_the_way_up() {
    let model = demo_model();
    let truth = DemoModel::default();
    let sk = model.skeleton.as_ref().expect("the demo has a [skeleton]");
    let mesh = &sk.surface;
    let mut away = Vec::new();
    for (i, t) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = t.map(|v| mesh.points[v]);
        let n = (b - a).cross(c - a);
        let centre = (a + b + c) / 3.0;
        let up = truth.fold.gradient(centre);
        if n.dot(up) <= 0.0 {
            away.push((i, centre));
        }
    }
    assert!(
        away.is_empty(),
        "{} of {} triangles face away from the way-up side, e.g. {:?}",
        away.len(),
        mesh.triangles.len(),
        away.first()
    );
}

#[test]
fn demo_skeleton_axis_estimate_matches_the_model_axis() {
    let model = demo_model();
    let truth = DemoModel::default();
    let sk = model.skeleton.as_ref().expect("the demo has a [skeleton]");
    let est = sk
        .skeleton
        .axis_estimate
        .as_ref()
        .expect("the demo's axis is \"auto\"");
    let true_axis = Axis::from_direction(truth.fold.axis()).unwrap();
    let angle = est.axis.angle_to_deg(&true_axis);
    eprintln!(
        "estimated axis {:.2}/{:.2}, model axis {:.2}/{:.2}: {angle:.2} deg apart; \
         cylindricity {:.4}",
        est.axis.trend_deg,
        est.axis.plunge_deg,
        true_axis.trend_deg,
        true_axis.plunge_deg,
        est.cylindricity
    );
    assert!(
        (true_axis.trend_deg - 207.15).abs() < 0.05 && (true_axis.plunge_deg - 22.53).abs() < 0.05,
        "model axis {true_axis:?}: expected 180 + atan(1.1 tan 25) = 207.15 / atan(tan 25 / \
         sqrt(1 + (1.1 tan 25)^2)) = 22.53"
    );
    assert!(
        angle < ANGLE,
        "estimated axis {:?} is {angle} deg from the model's {true_axis:?}",
        est.axis
    );
}

/// Median distance bound, metres (see the header).
const MED: f64 = 10.0;
/// 90th percentile distance bound, metres.
const P90: f64 = 80.0;
/// Largest distance bound, metres.
const MAX: f64 = 200.0;
/// Bound on the angle between the estimated and the model's axis, degrees.
const ANGLE: f64 = 3.0;

/// `[skeleton] skin = "nurbs"` in the demo's pipeline file: the written surface is the
/// exact skin's tessellation (within `skin_tolerance`, not smoothed), as close to
/// top_A as the lofted skin's bounds, and every triangle faces the way-up side.
#[test]
fn demo_skeleton_nurbs_skin_from_the_pipeline_file() {
    let base = common::demo_dir();
    let path = base.join("pipeline.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("[skeleton]\n"),
        "the demo has a [skeleton] table"
    );
    let text = text.replace(
        "[skeleton]\n",
        "[skeleton]\nskin = \"nurbs\"\nskin_tolerance = 2.0\n",
    );
    let mut cfg = pipeline::Config::from_toml(&text, &path).unwrap();
    cfg.resolve_paths(&base);
    let model = pipeline::build(&cfg, &mut NoProgress).unwrap();
    let truth = DemoModel::default();
    let sk = model.skeleton.as_ref().expect("the demo has a [skeleton]");
    let n = sk.nurbs.as_ref().expect("skin = \"nurbs\"");
    assert!(sk.dsi.is_none(), "the NURBS skin is not smoothed");
    assert_eq!(sk.surface.points, n.tessellation.points);
    assert!(
        n.tessellation.bound <= 2.0,
        "bound {}",
        n.tessellation.bound
    );
    let d = distances(&truth, horizon("top_A"), &sk.surface.points);
    let (med, p90, max) = (
        percentile(&d, 0.5),
        percentile(&d, 0.9),
        percentile(&d, 1.0),
    );
    eprintln!(
        "top_A NURBS skin: {} x {} control points, {} triangles at 2 m; median {med:.2} m, \
         p90 {p90:.2} m, max {max:.2} m",
        n.skinned.surface.count_u(),
        n.skinned.surface.count_v(),
        sk.surface.triangles.len()
    );
    assert!(
        med < MED && p90 < P90 && max < MAX,
        "median {med}, p90 {p90}, max {max}"
    );
    let mesh = &sk.surface;
    let away = mesh
        .triangles
        .iter()
        .filter(|t| {
            let [a, b, c] = t.map(|v| mesh.points[v]);
            (b - a)
                .cross(c - a)
                .dot(truth.fold.gradient((a + b + c) / 3.0))
                <= 0.0
        })
        .count();
    assert_eq!(away, 0, "of {} triangles", mesh.triangles.len());

    // A tolerance that is not a positive number of metres is refused, naming the key.
    let bad = text.replace("skin_tolerance = 2.0", "skin_tolerance = 0.0");
    let e = pipeline::Config::from_toml(&bad, &path)
        .and_then(|c| c.check().map(|()| c))
        .expect_err("skin_tolerance = 0");
    assert!(e.to_string().contains("skeleton.skin_tolerance"), "{e}");
}
