use std::path::Path;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).cloned().unwrap_or("scenarios/wall.yaml".into());
    let mut f = mrimp::scenario::load(Path::new(&path)).unwrap();
    for kv in args.iter().skip(2) {
        let (k, v) = kv.split_once('=').unwrap();
        f = mrimp::scenario::with_sweep_value(&f, Path::new(&path), k, v.parse().unwrap()).unwrap();
    }
    let robot = mrimp_urdf::load_robot(Path::new("robots/two_link.urdf"), None, mrimp_urdf::DriveRequirement::Required).unwrap();
    let r = mrimp::run::execute(&f, &robot.model, |_| {}).unwrap();
    let s = &r.summary;
    println!("finished {} {:?} onset {:?} peak {:.2} at {:?} final {:.3} emax {:?} dev {:?} vmax {:?} imax {:?} wall {:.3}",
        s.status.finished, s.status.stopped_because, s.contact_onset_s, s.peak_contact_force_n, s.peak_contact_time_s, s.final_contact_force_n,
        s.reference_error_max_abs_m, s.final_xd_minus_xm_m, s.max_abs_voltage_v, s.max_abs_current_a, s.wall_time_s);
    println!("P final {:?}", s.final_parameter_estimates);
    println!("events {:?} eta {}", s.contact_events, s.final_eta_hat);
    let t = r.record.column("t").unwrap();
    let cols = ["e[0]", "e[1]", "F_e_x", "v[0]", "v[1]", "mu_hat[0]", "mu_hat[1]", "eta_hat", "x_m[0]", "current[0]", "current[1]"];
    let data: Vec<Vec<f64>> = cols.iter().map(|c| r.record.column(c).unwrap()).collect();
    println!("{:>7} {}", "t", cols.iter().map(|c| format!("{c:>11}")).collect::<String>());
    for (k, tk) in t.iter().enumerate() {
        let show = [0.0, 0.5, 1.0, 1.49, 1.6, 2.0, 2.5, 2.8, 2.83, 2.86, 2.9, 3.0, 3.5, 4.0, 5.0, 6.0, 8.0, 10.0, 20.0, 40.0, 60.0];
        if show.iter().any(|s| (tk - s).abs() < 5e-4) {
            println!("{:7.3} {}", tk, data.iter().map(|d| format!("{:11.5}", d[k])).collect::<String>());
        }
    }
}
