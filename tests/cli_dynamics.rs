//! `mrimp dynamics`: runs the real binary and checks its JSON against the closed-form dynamics
//! of the paper's two-link arm (Table 1), identities on the UR5, and the input errors.

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};

use serde_json::{json, Value};

#[path = "support/cli.rs"]
mod cli;
use cli::{mrimp, text};

const EXIT_USAGE: i32 = 2;
const EXIT_INPUT: i32 = 3;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn robot(name: &str) -> String {
    root()
        .join("robots")
        .join(format!("{name}.urdf"))
        .to_str()
        .expect("UTF-8 path")
        .to_owned()
}

/// A states file under the system temp dir with a unique name, removed on drop.
struct TempFile(PathBuf);

impl TempFile {
    fn new(contents: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let p = std::env::temp_dir().join(format!(
            "mrimp-cli-dynamics-{}-{n}.json",
            std::process::id()
        ));
        std::fs::write(&p, contents).expect("temp file");
        TempFile(p)
    }

    fn path(&self) -> &str {
        self.0.to_str().expect("UTF-8 path")
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Runs `mrimp dynamics URDF --states FILE EXTRA…` and parses the output.
fn dynamics(urdf: &str, states: &str, extra: &[&str]) -> Vec<Value> {
    let file = TempFile::new(states);
    let mut args = vec!["dynamics", urdf, "--states", file.path()];
    args.extend_from_slice(extra);
    let out = mrimp(&args);
    assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).expect("dynamics prints JSON");
    v.as_array().expect("an array of states").clone()
}

/// Runs dynamics expecting failure; returns (exit code, stderr).
fn dynamics_err(urdf: &str, states: &str, extra: &[&str]) -> (Option<i32>, String) {
    let file = TempFile::new(states);
    let mut args = vec!["dynamics", urdf, "--states", file.path()];
    args.extend_from_slice(extra);
    let out = mrimp(&args);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(out.stdout.is_empty(), "no output on error");
    (out.status.code(), text(&out.stderr))
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap_or_else(|| panic!("not a number: {x}")))
        .collect()
}

fn mat_of(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array of rows: {v}"))
        .iter()
        .map(vec_of)
        .collect()
}

fn mat_vec(m: &[Vec<f64>], x: &[f64]) -> Vec<f64> {
    m.iter()
        .map(|row| {
            assert_eq!(row.len(), x.len());
            row.iter().zip(x).map(|(a, b)| a * b).sum()
        })
        .collect()
}

fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + y).collect()
}

fn norm(a: &[f64]) -> f64 {
    a.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// `a == b` to `rel` relative to the size of `b` (absolute below 1).
fn assert_close(a: &[f64], b: &[f64], rel: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = norm(b).max(1.0);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= rel * scale,
            "{what}[{i}]: {x} vs {y} (got {a:?}, expected {b:?})"
        );
    }
}

fn assert_close_mat(a: &[Vec<f64>], b: &[Vec<f64>], rel: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: rows");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert_close(x, y, rel, &format!("{what} row {i}"));
    }
}

// ---- the two-link arm in closed form (Table 1, gravity 9.81 along −y) --------------------------

const L1: f64 = 1.0;
const L2: f64 = 1.0;
const LC1: f64 = 0.5;
const LC2: f64 = 0.5;
const M1: f64 = 15.0;
const M2: f64 = 6.0;
const I1: f64 = 5.0;
const I2: f64 = 2.0;
const G: f64 = 9.81;

fn d_closed(q: &[f64]) -> Vec<Vec<f64>> {
    let c2 = q[1].cos();
    let d11 = M1 * LC1 * LC1 + M2 * (L1 * L1 + LC2 * LC2 + 2.0 * L1 * LC2 * c2) + I1 + I2;
    let d12 = M2 * (LC2 * LC2 + L1 * LC2 * c2) + I2;
    let d22 = M2 * LC2 * LC2 + I2;
    vec![vec![d11, d12], vec![d12, d22]]
}

fn c_closed(q: &[f64], qd: &[f64]) -> Vec<Vec<f64>> {
    let h = -M2 * L1 * LC2 * q[1].sin();
    vec![vec![h * qd[1], h * (qd[0] + qd[1])], vec![-h * qd[0], 0.0]]
}

fn g_closed(q: &[f64]) -> Vec<f64> {
    let c1 = q[0].cos();
    let c12 = (q[0] + q[1]).cos();
    vec![
        (M1 * LC1 + M2 * L1) * G * c1 + M2 * LC2 * G * c12,
        M2 * LC2 * G * c12,
    ]
}

/// D a + C v + G.
fn torque_closed(q: &[f64], qd: &[f64], v: &[f64], a: &[f64]) -> Vec<f64> {
    add(
        &add(&mat_vec(&d_closed(q), a), &mat_vec(&c_closed(q, qd), v)),
        &g_closed(q),
    )
}

const TWO_LINK_STATES: &str = r#"[
  {"q": {"shoulder": 0.3, "elbow": -0.7},
   "qd": {"elbow": 1.1, "shoulder": 0.5},
   "qdd": {"shoulder": -1.0, "elbow": 2.0}},
  {"qdd": {"shoulder": 0.25, "elbow": -3.5},
   "qd": {"shoulder": -2.0, "elbow": 0.75},
   "q": {"elbow": 2.4, "shoulder": -1.2}},
  {"q": {"shoulder": 0, "elbow": 0}, "qd": {"shoulder": 0, "elbow": 0},
   "qdd": {"shoulder": 0, "elbow": 0}},
  {"q": {"shoulder": 3.0, "elbow": 1.5707963267948966},
   "qd": {"shoulder": 4.0, "elbow": -5.0},
   "qdd": {"shoulder": 10, "elbow": 20},
   "qd_r": {"shoulder": 0.1, "elbow": -0.2},
   "qdd_r": {"shoulder": 3, "elbow": -4}}
]"#;

#[test]
fn two_link_matches_the_closed_form() {
    let out = dynamics(
        &robot("two_link"),
        TWO_LINK_STATES,
        &["--gravity", "0,-9.81,0"],
    );
    assert_eq!(out.len(), 4);
    let input: Value = serde_json::from_str(TWO_LINK_STATES).unwrap();
    for (k, (s, inp)) in out.iter().zip(input.as_array().unwrap()).enumerate() {
        let what = |w: &str| format!("state {k}: {w}");
        assert_eq!(s["joints"], json!(["shoulder", "elbow"]));
        let by_name = |field: &str| -> Vec<f64> {
            let f = inp
                .get(field)
                .unwrap_or_else(|| inp.get(field.trim_end_matches("_r")).unwrap());
            vec![
                f["shoulder"].as_f64().unwrap(),
                f["elbow"].as_f64().unwrap(),
            ]
        };
        let (q, qd, qdd) = (by_name("q"), by_name("qd"), by_name("qdd"));
        let (qd_r, qdd_r) = (by_name("qd_r"), by_name("qdd_r"));
        // the state is echoed in model order, bit for bit
        assert_eq!(vec_of(&s["q"]), q);
        assert_eq!(vec_of(&s["qd"]), qd);
        assert_eq!(vec_of(&s["qdd_r"]), qdd_r);

        let tau = vec_of(&s["tau"]);
        assert_close(
            &tau,
            &torque_closed(&q, &qd, &qd, &qdd),
            1e-12,
            &what("tau"),
        );
        let tau_sl = vec_of(&s["tau_sl"]);
        assert_close(
            &tau_sl,
            &torque_closed(&q, &qd, &qd_r, &qdd_r),
            1e-12,
            &what("tau_sl"),
        );
        let d = mat_of(&s["mass_matrix"]);
        assert_close_mat(&d, &d_closed(&q), 1e-12, &what("D"));
        assert_eq!(d[0][1], d[1][0], "{}", what("D symmetric"));
        assert_close_mat(
            &mat_of(&s["coriolis_matrix"]),
            &c_closed(&q, &qd),
            1e-12,
            &what("C"),
        );
        assert_close(&vec_of(&s["gravity"]), &g_closed(&q), 1e-12, &what("G"));

        // Y·π = τ
        let y = mat_of(&s["regressor"]);
        assert_eq!(y.len(), 2);
        assert!(y.iter().all(|r| r.len() == 20));
        let pi = vec_of(&s["parameters"]);
        assert_eq!(pi.len(), 20);
        assert_eq!(s["parameter_names"].as_array().unwrap().len(), 20);
        assert_eq!(s["parameter_names"][0], "link1.m");
        assert_eq!(s["parameter_names"][19], "link2.Izz");
        assert_eq!(pi[0], 15.0);
        assert_eq!(pi[10], 6.0);
        assert_close(&mat_vec(&y, &pi), &tau, 1e-9, &what("Y·π"));

        // the tool frame `ee` (the default) at the tip of link 2
        assert_eq!(s["frame"], "ee");
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        assert_close(
            &vec_of(&s["position"]),
            &[L1 * c1 + L2 * c12, L1 * s1 + L2 * s12, 0.0],
            1e-12,
            &what("position"),
        );
        assert_close_mat(
            &mat_of(&s["rotation"]),
            &[
                vec![c12, -s12, 0.0],
                vec![s12, c12, 0.0],
                vec![0.0, 0.0, 1.0],
            ],
            1e-12,
            &what("rotation"),
        );
        assert_close_mat(
            &mat_of(&s["jacobian_linear"]),
            &[
                vec![-L1 * s1 - L2 * s12, -L2 * s12],
                vec![L1 * c1 + L2 * c12, L2 * c12],
                vec![0.0, 0.0],
            ],
            1e-12,
            &what("jacobian_linear"),
        );
        assert_close_mat(
            &mat_of(&s["jacobian_angular"]),
            &[vec![0.0, 0.0], vec![0.0, 0.0], vec![1.0, 1.0]],
            1e-12,
            &what("jacobian_angular"),
        );
        assert_eq!(s["gravity_acceleration"], json!([0.0, -9.81, 0.0]));
    }

    // --frame names the same frame explicitly; another frame gives its own pose
    let explicit = dynamics(
        &robot("two_link"),
        TWO_LINK_STATES,
        &["--gravity", "0,-9.81,0", "--frame", "ee"],
    );
    assert_eq!(explicit, out);
    let link2 = dynamics(
        &robot("two_link"),
        TWO_LINK_STATES,
        &["--frame", "link2", "--gravity", "0,-9.81,0"],
    );
    let q = [0.3_f64, -0.7];
    assert_eq!(link2[0]["frame"], "link2");
    assert_close(
        &vec_of(&link2[0]["position"]),
        &[q[0].cos(), q[0].sin(), 0.0],
        1e-12,
        "link2 position",
    );
}

#[test]
fn two_link_voltage_level_matches_the_drive_equations() {
    // Table 2: R = 1.6, K_b = K_m = 0.26, J_m = 2e-4, B_m = 1e-3, r = 0.02, same for both joints.
    let (r, kb, km, jm, bm, gear) = (1.6, 0.26, 0.26, 2e-4, 1e-3, 0.02);
    let out = dynamics(
        &robot("two_link"),
        TWO_LINK_STATES,
        &["--gravity", "0,-9.81,0"],
    );
    for s in &out {
        let y = mat_of(&s["voltage_regressor"]);
        let p = vec_of(&s["voltage_parameters"]);
        assert_eq!(p.len(), 22);
        assert_eq!(s["voltage_parameter_names"].as_array().unwrap().len(), 22);
        let u = vec_of(&s["voltage"]);
        assert_close(&mat_vec(&y, &p), &u, 1e-9, "Y_v·P");
        let tau_sl = vec_of(&s["tau_sl"]);
        let qd_r = vec_of(&s["qd_r"]);
        let qdd_r = vec_of(&s["qdd_r"]);
        let expected: Vec<f64> = (0..2)
            .map(|i| {
                r * gear / km * tau_sl[i]
                    + r * jm / (km * gear) * qdd_r[i]
                    + (r * bm / (km * gear) + kb / gear) * qd_r[i]
            })
            .collect();
        assert_close(&u, &expected, 1e-9, "voltage");
    }
}

#[test]
fn default_gravity_is_minus_z() {
    // Gravity along −z is normal to the plane of the two-link arm: G = 0.
    let out = dynamics(
        &robot("two_link"),
        r#"{"q": [0.3, -0.7], "qd": [0, 0], "qdd": [0, 0]}"#,
        &[],
    );
    assert_eq!(out.len(), 1, "one state object gives an array of one");
    assert_eq!(out[0]["gravity_acceleration"], json!([0.0, 0.0, -9.81]));
    assert_close(&vec_of(&out[0]["gravity"]), &[0.0, 0.0], 1e-12, "G");
    assert_close(&vec_of(&out[0]["tau"]), &[0.0, 0.0], 1e-12, "tau");
}

#[test]
fn ur5_array_states_satisfy_the_identities() {
    let states = r#"[
      {"q": [0.1, -1.2, 1.5, -0.4, 1.57, 0.3], "qd": [0.5, -0.3, 0.8, 1.0, -0.6, 2.0],
       "qdd": [1.0, 2.0, -1.5, 0.3, 0.7, -2.2]},
      {"q": [2.0, -0.5, -2.5, 1.0, -1.0, 0.0], "qd": [0, 0, 0, 0, 0, 0],
       "qdd": [0, 0, 0, 0, 0, 0]},
      {"q": [-3.0, 0.2, 0.4, 0.6, 0.8, 1.0], "qd": [-1, 1, -1, 1, -1, 1],
       "qdd": [3, -3, 3, -3, 3, -3]}
    ]"#;
    let out = dynamics(&robot("ur5"), states, &[]);
    assert_eq!(out.len(), 3);
    for (k, s) in out.iter().enumerate() {
        let n = 6;
        assert_eq!(s["joints"].as_array().unwrap().len(), n);
        assert_eq!(s["joints"][0], "shoulder_pan_joint");
        let tau = vec_of(&s["tau"]);
        let tau_sl = vec_of(&s["tau_sl"]);
        assert_close(&tau_sl, &tau, 1e-12, &format!("state {k}: tau_sl = tau"));
        assert_eq!(s["qd_r"], s["qd"]);
        assert_eq!(s["qdd_r"], s["qdd"]);
        let y = mat_of(&s["regressor"]);
        assert_eq!(y.len(), n);
        assert!(y.iter().all(|r| r.len() == 10 * n));
        let pi = vec_of(&s["parameters"]);
        assert_eq!(pi.len(), 10 * n);
        assert_close(&mat_vec(&y, &pi), &tau, 1e-9, &format!("state {k}: Y·π"));

        // τ = D q̈ + C q̇ + G from the printed matrices
        let d = mat_of(&s["mass_matrix"]);
        let c = mat_of(&s["coriolis_matrix"]);
        let qd = vec_of(&s["qd"]);
        let qdd = vec_of(&s["qdd"]);
        let rebuilt = add(
            &add(&mat_vec(&d, &qdd), &mat_vec(&c, &qd)),
            &vec_of(&s["gravity"]),
        );
        assert_close(&rebuilt, &tau, 1e-9, &format!("state {k}: D q̈ + C q̇ + G"));
        assert_eq!(d.len(), n);
        for (i, row) in d.iter().enumerate() {
            for (j, dij) in row.iter().enumerate() {
                assert!(
                    (dij - d[j][i]).abs() <= 1e-12 * row[i].abs().max(1.0),
                    "D symmetric"
                );
            }
        }
        assert_eq!(s["frame"], "tool0");
        assert_eq!(mat_of(&s["jacobian_linear"]).len(), 3);
        assert!(mat_of(&s["jacobian_angular"]).iter().all(|r| r.len() == n));
    }
}

#[test]
fn default_frames_are_the_tool_frames() {
    let zero = |n: usize| {
        let z = vec![0.0; n];
        json!({"q": z, "qd": z, "qdd": z}).to_string()
    };
    for (name, n, frame) in [
        ("two_link", 2, "ee"),
        ("three_link", 3, "ee"),
        ("ur5", 6, "tool0"),
        ("panda", 7, "panda_hand_tcp"),
        ("prismatic_branch", 4, "finger_right_tip"),
    ] {
        let out = dynamics(&robot(name), &zero(n), &[]);
        assert_eq!(out[0]["frame"], frame, "{name}");
    }
}

#[test]
fn states_from_standard_input() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mrimp"))
        .args(["dynamics", &robot("two_link"), "--states", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mrimp runs");
    {
        use std::io::Write;
        let mut stdin = child.stdin.take().expect("stdin");
        stdin
            .write_all(br#"[{"q": [0, 0], "qd": [0, 0], "qdd": [1, 0]}]"#)
            .expect("write stdin");
    }
    let out = child.wait_with_output().expect("mrimp ends");
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    // q = 0, q̈ = (1, 0): τ = first column of D(0)
    let d = d_closed(&[0.0, 0.0]);
    assert_close(&vec_of(&v[0]["tau"]), &[d[0][0], d[1][0]], 1e-12, "tau");
}

#[test]
fn numbers_keep_full_precision() {
    let q0 = 0.123_456_789_012_345_68_f64;
    let q1 = -1.0e-17_f64;
    let states = format!(r#"[{{"q": [{q0:?}, {q1:?}], "qd": [0, 0], "qdd": [0, 0]}}]"#);
    let out = dynamics(&robot("two_link"), &states, &["--gravity", "0,-9.81,0"]);
    assert_eq!(vec_of(&out[0]["q"]), vec![q0, q1]);
    // G at this q from the closed form, to the last bits
    assert_close(
        &vec_of(&out[0]["gravity"]),
        &g_closed(&[q0, q1]),
        1e-14,
        "G",
    );
}

#[test]
fn bad_states_exit_3_naming_state_and_field() {
    let two = robot("two_link");
    let ok = r#"{"q": [0, 0], "qd": [0, 0], "qdd": [0, 0]}"#;
    let cases: Vec<(String, Vec<&str>)> = vec![
        // wrong length
        (
            format!(r#"[{ok}, {{"q": [0, 0], "qd": [0, 0, 0], "qdd": [0, 0]}}]"#),
            vec!["state 1", "field 'qd'", "3 values", "2 joints"],
        ),
        // unknown joint name
        (
            format!(
                r#"[{ok}, {ok}, {{"q": {{"shoulder": 0, "elbow": 0, "wrist": 1}}, "qd": [0, 0], "qdd": [0, 0]}}]"#
            ),
            vec!["state 2", "field 'q'", "'wrist'"],
        ),
        // missing joint
        (
            r#"[{"q": [0, 0], "qd": {"shoulder": 0}, "qdd": [0, 0]}]"#.to_owned(),
            vec!["state 0", "field 'qd'", "'elbow'"],
        ),
        // "NaN" as a string
        (
            format!(r#"[{ok}, {{"q": [0, 0], "qd": [0, 0], "qdd": [0, "NaN"]}}]"#),
            vec!["state 1", "field 'qdd'", "element 1", "NaN"],
        ),
        // 1e999: serde_json reports "number out of range"
        (
            format!(
                r#"[{ok}, {{"q": [0, 0], "qd": [0, 0], "qdd": [0, 0], "qd_r": {{"shoulder": 1e999, "elbow": 0}}}}]"#
            ),
            vec![
                "state 1",
                "field 'qd_r'",
                "joint 'shoulder'",
                "out of range",
            ],
        ),
        // a number that is not a number at all
        (
            r#"[{"q": [0, null], "qd": [0, 0], "qdd": [0, 0]}]"#.to_owned(),
            vec!["state 0", "field 'q'", "element 1"],
        ),
        // missing required field
        (
            format!(r#"[{ok}, {{"q": [0, 0], "qdd": [0, 0]}}]"#),
            vec!["state 1", "field 'qd'", "missing"],
        ),
        // unknown field
        (
            r#"{"q": [0, 0], "qd": [0, 0], "qdd": [0, 0], "qddr": [0, 0]}"#.to_owned(),
            vec!["state 0", "unknown field 'qddr'"],
        ),
        // not JSON
        ("[{\"q\": [0, 0],".to_owned(), vec!["line 1"]),
        ("[]".to_owned(), vec!["no state"]),
        ("42".to_owned(), vec!["array of states"]),
    ];
    for (states, needles) in cases {
        let (code, stderr) = dynamics_err(&two, &states, &[]);
        assert_eq!(code, Some(EXIT_INPUT), "{states}: {stderr}");
        assert!(stderr.starts_with("mrimp: error: "), "{stderr}");
        assert!(
            stderr.contains("mrimp-cli-dynamics-"),
            "file named: {stderr}"
        );
        for needle in needles {
            assert!(stderr.contains(needle), "{needle:?} missing in {stderr:?}");
        }
    }

    // an unreadable states file
    let missing = std::env::temp_dir().join(format!("mrimp-no-such-{}.json", std::process::id()));
    let out = mrimp(&["dynamics", &two, "--states", missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(EXIT_INPUT));
    assert!(text(&out.stderr).contains("mrimp-no-such-"));
}

#[test]
fn bad_urdf_exits_3() {
    let dir = std::env::temp_dir().join(format!("mrimp-cli-dynamics-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("broken.urdf");
    let good = std::fs::read_to_string(robot("two_link")).unwrap();
    std::fs::write(
        &urdf,
        good.replace("<parent link=\"link1\"/>", "<parent link=\"nowhere\"/>"),
    )
    .unwrap();
    let (code, stderr) = dynamics_err(
        urdf.to_str().unwrap(),
        r#"{"q": [0, 0], "qd": [0, 0], "qdd": [0, 0]}"#,
        &[],
    );
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(code, Some(EXIT_INPUT));
    assert!(
        stderr.contains("broken.urdf") && stderr.contains("elbow"),
        "{stderr}"
    );
}

#[test]
fn bad_gravity_and_unknown_frame_are_usage_errors_naming_them() {
    let two = robot("two_link");
    let ok = r#"{"q": [0, 0], "qd": [0, 0], "qdd": [0, 0]}"#;
    for g in ["0,-9.81", "0,x,0", "1,2,3,4", "0,inf,0", ""] {
        let (code, stderr) = dynamics_err(&two, ok, &["--gravity", g]);
        assert_eq!(code, Some(EXIT_USAGE), "{g:?}: {stderr}");
        assert!(
            stderr.contains("--gravity") && stderr.contains(g),
            "{stderr}"
        );
    }
    let (code, stderr) = dynamics_err(&two, ok, &["--frame", "tool9"]);
    assert_eq!(code, Some(EXIT_USAGE));
    assert!(stderr.starts_with("mrimp: error: "), "{stderr}");
    assert!(
        stderr.contains("'tool9'") && stderr.contains("ee"),
        "{stderr}"
    );
}

#[test]
fn help_describes_every_option_with_units() {
    let out = mrimp(&["dynamics", "--help"]);
    assert!(out.status.success());
    let help = text(&out.stdout);
    for needle in [
        "--states",
        "--frame",
        "--gravity",
        "--motors",
        "m/s²",
        "rad/s",
        "N·m",
        "qd_r",
        "qdd_r",
        "jacobian_linear",
        "Exit codes",
    ] {
        assert!(help.contains(needle), "{needle} missing in\n{help}");
    }
}
