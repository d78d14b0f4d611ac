//! SVG figures of a plan (`wirebend figures`): the desired curve with its polygonal
//! approximation and bend labels, and the wire's shape after each bend of the sequence
//! (as the paper's figures show them). Shapes are drawn in wire (= curve) coordinates,
//! projected onto the plane that fits the desired curve best, so planar curves appear
//! undistorted.

use crate::geom::{Frame, Vec3};
use crate::plan::document::{Plan, vec3};
use std::fmt::Write;

/// The two main directions of a point cloud (power iteration on its covariance).
fn best_plane(points: &[Vec3]) -> (Vec3, Vec3, Vec3) {
    let n = points.len().max(1) as f64;
    let mean = points.iter().fold(Vec3::ZERO, |a, &p| a + p) / n;
    let mut c = [[0.0f64; 3]; 3];
    for p in points {
        let d = (*p - mean).to_array();
        for i in 0..3 {
            for j in 0..3 {
                c[i][j] += d[i] * d[j];
            }
        }
    }
    let apply = |v: Vec3| {
        let a = v.to_array();
        Vec3::new(
            c[0][0] * a[0] + c[0][1] * a[1] + c[0][2] * a[2],
            c[1][0] * a[0] + c[1][1] * a[1] + c[1][2] * a[2],
            c[2][0] * a[0] + c[2][1] * a[1] + c[2][2] * a[2],
        )
    };
    let power = |start: Vec3, against: Option<Vec3>| {
        let mut v = start.normalize();
        for _ in 0..100 {
            let mut w = apply(v);
            if let Some(a) = against {
                w -= a * w.dot(a);
            }
            if w.length() < 1e-18 {
                break;
            }
            v = w.normalize();
        }
        v
    };
    let u = power(Vec3::new(1.0, 0.3, 0.1), None);
    let seed = if u.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let v = power(seed - u * seed.dot(u), Some(u));
    (mean, u, v)
}

struct View {
    origin: Vec3,
    u: Vec3,
    v: Vec3,
    scale: f64,
    min: (f64, f64),
    size: (f64, f64),
}

impl View {
    fn new(points: &[Vec3], width: f64, margin: f64) -> View {
        let (origin, u, v) = best_plane(points);
        let uv: Vec<(f64, f64)> = points
            .iter()
            .map(|p| ((*p - origin).dot(u), (*p - origin).dot(v)))
            .collect();
        let (mut lo, mut hi) = ((f64::MAX, f64::MAX), (f64::MIN, f64::MIN));
        for (a, b) in &uv {
            lo = (lo.0.min(*a), lo.1.min(*b));
            hi = (hi.0.max(*a), hi.1.max(*b));
        }
        let span = (hi.0 - lo.0).max(hi.1 - lo.1).max(1e-6);
        let scale = (width - 2.0 * margin) / span;
        View {
            origin,
            u,
            v,
            scale,
            min: (lo.0 - margin / scale, lo.1 - margin / scale),
            size: (
                (hi.0 - lo.0) * scale + 2.0 * margin,
                (hi.1 - lo.1) * scale + 2.0 * margin,
            ),
        }
    }
    fn xy(&self, p: Vec3) -> (f64, f64) {
        let d = p - self.origin;
        (
            (d.dot(self.u) - self.min.0) * self.scale,
            self.size.1 - (d.dot(self.v) - self.min.1) * self.scale,
        )
    }
    fn path(&self, points: &[Vec3]) -> String {
        let mut s = String::new();
        for (i, p) in points.iter().enumerate() {
            let (x, y) = self.xy(*p);
            let _ = write!(s, "{}{x:.2},{y:.2} ", if i == 0 { "M" } else { "L" });
        }
        s
    }
}

/// The desired curve (grey), its simplified polyline (blue) and the bend numbers.
pub fn curve_figure(plan: &Plan) -> String {
    let desired: Vec<Vec3> = plan.input.desired.iter().map(vec3).collect();
    let poly: Vec<Vec3> = plan.input.polyline.iter().map(vec3).collect();
    let all: Vec<Vec3> = desired.iter().chain(&poly).copied().collect();
    let view = View::new(&all, 640.0, 40.0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0}\" height=\"{:.0}\" font-family=\"sans-serif\" font-size=\"13\">",
        view.size.0.max(760.0),
        view.size.1 + 30.0
    );
    let _ = writeln!(
        s,
        "<text x=\"10\" y=\"{:.0}\">{} — desired curve (grey, {} points), RDP polyline (blue, {}, fit error {:.3} mm), bends numbered</text>",
        view.size.1 + 20.0,
        xml(&plan.input.source),
        plan.input.point_count,
        plan.input
            .tolerance
            .map_or("a bend set: no tolerance".to_string(), |t| format!(
                "tolerance {:.2} mm",
                t * 1e3
            )),
        plan.input.fit_error * 1e3
    );
    let _ = writeln!(
        s,
        "<path d=\"{}\" fill=\"none\" stroke=\"#999\" stroke-width=\"3\"/>",
        view.path(&desired)
    );
    let _ = writeln!(
        s,
        "<path d=\"{}\" fill=\"none\" stroke=\"#1f5fbf\" stroke-width=\"1.5\"/>",
        view.path(&poly)
    );
    for (i, p) in poly.iter().enumerate() {
        let (x, y) = view.xy(*p);
        let _ = writeln!(
            s,
            "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"3\" fill=\"#1f5fbf\"/>"
        );
        if i > 0 && i + 1 < poly.len() {
            let _ = writeln!(
                s,
                "<text x=\"{:.2}\" y=\"{:.2}\" fill=\"#b00060\" font-weight=\"bold\">{}</text>",
                x + 6.0,
                y - 6.0,
                i
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

/// The wire after each bend of the sequence, one panel per step, the new bend marked.
pub fn sequence_figure(plan: &Plan) -> String {
    let shapes: Vec<(String, Vec<Vec3>, Option<Vec3>)> = plan
        .sequence
        .iter()
        .enumerate()
        .map(|(k, step)| {
            let to_wire: Frame = step.placement.inverse();
            let pts: Vec<Vec3> = step
                .wire_after
                .iter()
                .map(|p| to_wire.point(vec3(p)))
                .collect();
            let bend = plan.bend_set.bends.get(step.bend);
            let mark = bend.and_then(|b| {
                // The sampled point nearest the bend's middle along the wire.
                let mut s = 0.0;
                let mid = b.s + 0.5 * b.angle.abs() * plan.bend_set.bend_radius;
                pts.windows(2).find_map(|w| {
                    s += w[0].distance(w[1]);
                    (s >= mid).then_some(w[1])
                })
            });
            let title = match bend {
                Some(b) => format!(
                    "{}. bend {} ({:.0}°, {})",
                    k + 1,
                    step.bend + 1,
                    b.angle.to_degrees(),
                    step.direction.name()
                ),
                None => format!("{}. bend {}", k + 1, step.bend + 1),
            };
            (title, pts, mark)
        })
        .collect();
    let all: Vec<Vec3> = shapes
        .iter()
        .flat_map(|(_, p, _)| p.iter().copied())
        .collect();
    let panel = 260.0;
    let cols = shapes.len().clamp(1, 4);
    let rows = shapes.len().div_ceil(cols).max(1);
    let view = View::new(&all, panel, 20.0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0}\" height=\"{:.0}\" font-family=\"sans-serif\" font-size=\"12\">",
        cols as f64 * panel,
        rows as f64 * (view.size.1 + 24.0) + 24.0
    );
    let _ = writeln!(
        s,
        "<text x=\"8\" y=\"16\">{} — the wire after each bend, in bending order (held end: the curve's {}); the new bend in red</text>",
        xml(&plan.input.source),
        plan.input.held_end
    );
    for (k, (title, pts, mark)) in shapes.iter().enumerate() {
        let (cx, cy) = (
            (k % cols) as f64 * panel,
            24.0 + (k / cols) as f64 * (view.size.1 + 24.0),
        );
        let _ = writeln!(s, "<g transform=\"translate({cx:.1},{cy:.1})\">");
        let _ = writeln!(
            s,
            "<rect x=\"2\" y=\"2\" width=\"{:.0}\" height=\"{:.0}\" fill=\"none\" stroke=\"#ddd\"/>",
            panel - 4.0,
            view.size.1 + 16.0
        );
        let _ = writeln!(s, "<text x=\"8\" y=\"16\">{}</text>", xml(title));
        let _ = writeln!(s, "<g transform=\"translate(0,16)\">");
        let _ = writeln!(
            s,
            "<path d=\"{}\" fill=\"none\" stroke=\"#333\" stroke-width=\"2\"/>",
            view.path(pts)
        );
        if let Some(m) = mark {
            let (x, y) = view.xy(*m);
            let _ = writeln!(
                s,
                "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"5\" fill=\"#d00\"/>"
            );
        }
        s.push_str("</g></g>\n");
    }
    s.push_str("</svg>\n");
    s
}

fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
