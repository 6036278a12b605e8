//! Writes the robots of `benches/dynamics.rs` (after mrimp-urdf has merged fixed joints) as one
//! line per joint for `../bench.cpp`, so that Pinocchio times exactly the same trees:
//! `parent axis_index axis_sign R(3×3, row-major) t(3) mass com(3) I_com(3×3) lower upper`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use mrimp_dynamics::random::humanoid_tree;
use mrimp_dynamics::{JointKind, Model};

fn dump(model: &Model) -> Result<String, String> {
    let mut out = String::new();
    for (i, j) in model.joints().iter().enumerate() {
        if j.kind != JointKind::Revolute {
            return Err(format!(
                "joint '{}': only revolute joints are written",
                j.name
            ));
        }
        let k = (0..3)
            .find(|&k| j.axis[k].abs() == 1.0)
            .ok_or_else(|| format!("joint '{}': axis is not a coordinate axis", j.name))?;
        let inertia = model.inertia(i);
        let com = inertia
            .com()
            .ok_or_else(|| format!("body of joint '{}' is massless", j.name))?;
        let i_com = inertia.inertia_about_com();
        let (r, t) = (&j.placement.rot, &j.placement.trans);
        let parent = j.parent.map_or(-1, |p| p as i64);
        let mut fields = vec![
            parent.to_string(),
            k.to_string(),
            format!("{:e}", j.axis[k]),
        ];
        fields.extend(r.transpose().iter().map(|x| format!("{x:e}")));
        fields.extend(t.iter().map(|x| format!("{x:e}")));
        fields.push(format!("{:e}", inertia.mass));
        fields.extend(com.iter().map(|x| format!("{x:e}")));
        fields.extend(i_com.transpose().iter().map(|x| format!("{x:e}")));
        fields.push(format!("{:e}", j.limits.lower));
        fields.push(format!("{:e}", j.limits.upper));
        writeln!(out, "{}", fields.join(" ")).map_err(|e| e.to_string())?;
    }
    Ok(out)
}

fn main() -> Result<(), String> {
    let out_dir = PathBuf::from(std::env::args().nth(1).ok_or("usage: dump OUT_DIR")?);
    let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../robots");
    let mut models = vec![("humanoid44".to_string(), humanoid_tree(44))];
    for name in ["two_link", "ur5", "panda"] {
        let urdf = robots.join(format!("{name}.urdf"));
        let robot = mrimp_urdf::load_robot(&urdf, None, mrimp_urdf::DriveRequirement::IfPresent)
            .map_err(|e| e.to_string())?;
        models.push((name.to_string(), robot.model));
    }
    for (name, model) in &models {
        let path = out_dir.join(format!("{name}.txt"));
        std::fs::write(&path, dump(model)?).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}
