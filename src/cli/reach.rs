use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;
use wirebend::geom::{Frame, Mat3, Vec3, rotation};
use wirebend::machine::Machine;
use wirebend::robot::{Cell, CellFile, HandE};

#[derive(clap::Args)]
pub struct Args {
    /// Machine description (TOML); defaults to the paper's machine.
    #[arg(long)]
    pub machine: Option<PathBuf>,
    /// Wire diameter (mm).
    #[arg(long, default_value_t = 1.6)]
    pub wire_diameter: f64,
    /// Cell description (TOML); defaults to the compiled-in cell.
    #[arg(long)]
    pub cell: Option<PathBuf>,
    /// Write the cell as TOML to this file (a starting point for your own cell).
    #[arg(long)]
    pub dump_cell: Option<PathBuf>,
    /// Also move the machine toward and away from the robot and count reachable grasps
    /// at each distance: how the default placement was chosen.
    #[arg(long)]
    pub scan: bool,
    /// Write the map as SVG too.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

/// Collision-free IK branches for every grasp distance and approach angle of a wire
/// resting on the die for a positive bend.
fn reach_map(cell: &Cell, machine: &Machine, d: f64) -> Vec<Vec<usize>> {
    let gripper = HandE::closed_on(d);
    let r = machine.bend_radius(d);
    let plate = machine.punch_home_angle(d);
    let tangent_b = Vec3::new(-plate.sin(), plate.cos(), 0.0);
    let touch_b = Vec3::new(r * plate.cos(), r * plate.sin(), 0.0);
    let tangent = cell.machine_pose.vector(tangent_b);
    let steps = (360.0 / APPROACH_STEP_DEG) as usize;
    DISTANCES_MM
        .iter()
        .map(|&dist| {
            let point = cell.machine_pose.point(touch_b - tangent_b * dist * 1e-3);
            (0..steps)
                .map(|k| {
                    let grasp =
                        grasp_frame(point, tangent, (k as f64 * APPROACH_STEP_DEG).to_radians());
                    cell.ik_tcp_branches(&grasp)
                        .iter()
                        .filter(|q| cell.collides(q, &gripper, None).is_none())
                        .count()
                })
                .collect()
        })
        .collect()
}

/// Grasp distances from the bend point along the held part (m) and approach angles
/// about the wire axis (rad, 0 = from above) that the map covers.
const DISTANCES_MM: [f64; 7] = [40.0, 60.0, 80.0, 100.0, 120.0, 140.0, 160.0];
const APPROACH_STEP_DEG: f64 = 15.0;

/// The grasp frame holding a wire that runs along `tangent` through `point`,
/// approached at `angle` about the wire from straight above.
pub fn grasp_frame(point: Vec3, tangent: Vec3, angle: f64) -> Frame {
    let down = -Vec3::Z;
    let z0 = (down - tangent * down.dot(tangent)).normalize();
    let z = rotation(tangent, angle) * z0;
    let x = tangent.cross(z);
    Frame::new(Mat3::from_cols(x, tangent, z), point)
}

pub fn run(args: Args) -> Result<ExitCode> {
    let machine = wirebend::machine::Machine::load(args.machine.as_deref())?;
    let layout = CellFile::load(args.cell.as_deref())?;
    if let Some(path) = &args.dump_cell {
        super::common::write_file(path, &layout.to_toml())?;
        println!("wrote {}", path.display());
        return Ok(ExitCode::SUCCESS);
    }
    let d = args.wire_diameter * 1e-3;
    if !(d.is_finite() && d > 0.0) {
        anyhow::bail!("--wire-diameter must be a positive number of mm");
    }
    let cell = layout.build(&machine);
    let steps = (360.0 / APPROACH_STEP_DEG) as usize;
    println!(
        "reach: {} at ({:.0}, {:.0}, {:.0}) mm, bender at ({:.0}, {:.0}, {:.0}) mm; wire resting on the die for a positive bend",
        cell.arm.name,
        cell.base.pos.x * 1e3,
        cell.base.pos.y * 1e3,
        cell.base.pos.z * 1e3,
        cell.machine_pose.pos.x * 1e3,
        cell.machine_pose.pos.y * 1e3,
        cell.machine_pose.pos.z * 1e3
    );
    println!(
        "rows: grasp distance from the bend point along the held part; columns: approach angle about the wire (0° = from above), {APPROACH_STEP_DEG}° steps"
    );
    println!("cell: collision-free IK branches of the 8 ('.' none)");
    print!("{:>8} ", "mm \\ deg");
    for k in 0..steps {
        print!("{:>4}", (k as f64 * APPROACH_STEP_DEG) as i64);
    }
    println!();
    let map = reach_map(&cell, &machine, d);
    for (row, dist) in map.iter().zip(DISTANCES_MM) {
        print!("{:>8} ", dist);
        for &n in row {
            if n == 0 {
                print!("{:>4}", ".");
            } else {
                print!("{:>4}", n);
            }
        }
        println!();
    }
    let reachable = map.iter().flatten().filter(|&&n| n > 0).count();
    println!(
        "{reachable} of {} grasp poses reachable without collision",
        map.len() * steps
    );
    if args.scan {
        println!("scan: the machine moved along the robot's x axis (other settings as above)");
        println!(
            "{:>10}  {:>9}  {:>24}",
            "x [mm]", "reachable", "distances with a grasp"
        );
        for x in (150..=450).step_by(25) {
            let mut moved = layout.clone();
            moved.machine.position_mm[0] = x as f64;
            let m = reach_map(&moved.build(&machine), &machine, d);
            let count = m.iter().flatten().filter(|&&n| n > 0).count();
            let rows = m.iter().filter(|r| r.iter().any(|&n| n > 0)).count();
            println!("{x:>10}  {count:>9}  {rows:>17} of {}", m.len());
        }
    }
    if let Some(path) = &args.svg {
        super::common::write_file(path, &svg(&map))?;
        println!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn svg(map: &[Vec<usize>]) -> String {
    let (cw, ch) = (24.0, 24.0);
    let cols = map.first().map_or(0, |r| r.len());
    let max = map.iter().flatten().copied().max().unwrap_or(1).max(1) as f64;
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\" font-size=\"10\">\n",
        70.0 + cw * cols as f64,
        40.0 + ch * map.len() as f64
    );
    out.push_str("<text x=\"4\" y=\"14\">grasp distance [mm] × approach angle [deg]: collision-free IK branches</text>\n");
    for (i, row) in map.iter().enumerate() {
        let y = 24.0 + ch * i as f64;
        out.push_str(&format!(
            "<text x=\"4\" y=\"{:.0}\">{}</text>\n",
            y + 16.0,
            DISTANCES_MM[i]
        ));
        for (j, &n) in row.iter().enumerate() {
            let shade = 255.0 - 200.0 * n as f64 / max;
            let fill = if n == 0 {
                "#d33".to_string()
            } else {
                format!("rgb({0:.0},{1:.0},{0:.0})", shade, 255.0)
            };
            out.push_str(&format!(
                "<rect x=\"{:.0}\" y=\"{:.0}\" width=\"{cw}\" height=\"{ch}\" fill=\"{fill}\" stroke=\"#fff\"/>\n",
                60.0 + cw * j as f64,
                y
            ));
        }
    }
    out.push_str("</svg>\n");
    out
}
