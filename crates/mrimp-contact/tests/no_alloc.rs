//! The hot path does not allocate.
//!
//! The workspace's counting global allocator (`tests/support/counting_alloc.rs`: it counts
//! the measuring thread only, so the test harness's own threads do not interfere) checks
//! that [`Environment::query_into`], [`Environment::wrench`] and [`contact`] perform zero
//! heap allocations, for every shape kind, both tool kinds, in and out of contact.

use mrimp_contact::{
    contact, link_contact, paper, ContactError, ContactLaw, EnvShape, Environment, LinkGeometry,
    LinkShape, ShapeContact, ToolShape,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

#[path = "../../../tests/support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::count;

#[test]
fn queries_do_not_allocate() {
    let rot = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.7);
    let mut env = Environment::with_capacity(5);
    env.push(paper::wall(), paper::law());
    let law = ContactLaw::new(1.0e4, 50.0).expect("valid");
    let bx = EnvShape::cuboid(
        Vector3::new(0.2, 0.1, 0.05),
        Isometry3::from_parts(Translation3::new(1.0, 0.5, 0.3), rot),
    );
    env.push(bx.expect("valid"), law);
    env.push(
        EnvShape::ball(0.3, Point3::new(1.1, 0.6, 0.3)).expect("valid"),
        law,
    );
    let cap = EnvShape::capsule(
        0.4,
        0.1,
        Isometry3::from_parts(Translation3::new(1.2, 0.4, 0.3), rot),
    );
    env.push(cap.expect("valid"), law);
    let tools = [
        ToolShape::point(),
        ToolShape::ball(0.02, Isometry3::translation(0.0, 0.0, 0.05)).expect("valid"),
    ];
    let mut buf = vec![ShapeContact::default(); env.len()];
    let v = Vector3::new(0.1, -0.2, 0.05);

    let mut contacts = 0;
    let allocations = count(|| {
        for tool in &tools {
            for k in 0..200 {
                let s = k as f64 / 200.0;
                let pose = Isometry3::translation(0.8 + 0.6 * s, 0.3 + 0.4 * s, 0.2 + 0.2 * s);
                let summary = env.query_into(tool, &pose, &v, &mut buf).expect("query");
                contacts += summary.count;
                let again = env.wrench(tool, &pose, &v).expect("query");
                assert_eq!(again, summary);
                for id in 0..env.len() {
                    let Some((shape, _)) = env.get(id) else {
                        continue;
                    };
                    let _ = contact(shape, tool, &pose, &v).expect("query");
                }
            }
        }
    });
    assert_eq!(allocations, 0, "the hot path allocated");
    // Self-check: the counter does see an allocation on this thread.
    assert!(count(|| drop(std::hint::black_box(Box::new(1u64)))) > 0);
    // The sweep really did exercise contacts.
    assert!(contacts > 100, "only {contacts} contacts");
}

/// Every link-shape pair, the box and capsule obstacles included (GJK distance, separating
/// axes, and EPA for a box against a cylinder once `prepare_thread` has grown its buffers),
/// allocates nothing while penetrating or clear.
#[test]
fn link_queries_do_not_allocate() {
    mrimp_contact::prepare_thread();
    let rot = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.7);
    let place = |x: f64| Isometry3::from_parts(Translation3::new(x, 0.0, 0.0), rot);
    let envs = [
        EnvShape::half_space(Point3::new(0.0, 0.0, -0.05), Vector3::z()).expect("valid"),
        EnvShape::ball(0.1, Point3::origin()).expect("valid"),
        EnvShape::cuboid(Vector3::new(0.1, 0.08, 0.06), place(0.0)).expect("valid"),
        EnvShape::capsule(0.1, 0.05, place(0.0)).expect("valid"),
    ];
    let shapes = [
        LinkGeometry::Cuboid {
            half_extents: Vector3::new(0.04, 0.03, 0.02),
        },
        LinkGeometry::Cylinder {
            half_height: 0.05,
            radius: 0.02,
        },
        LinkGeometry::Ball { radius: 0.03 },
        LinkGeometry::Capsule {
            half_height: 0.05,
            radius: 0.02,
        },
    ]
    .map(|g| LinkShape::new(g, Isometry3::identity()).expect("valid"));
    let mut contacts = 0;
    let allocations = count(|| {
        for env in &envs {
            for shape in &shapes {
                for k in 0..100 {
                    let s = k as f64 / 100.0;
                    let q = UnitQuaternion::from_euler_angles(3.0 * s, 1.0 - s, 2.0 * s);
                    let pose = Isometry3::from_parts(
                        Translation3::new(0.3 * s - 0.15, 0.12 - 0.1 * s, 0.1 - 0.15 * s),
                        q,
                    );
                    match link_contact(env, shape, &pose) {
                        Ok(Some(_)) => contacts += 1,
                        Ok(None) | Err(ContactError::CoresOverlap) => {}
                        Err(e) => panic!("{e}"),
                    }
                }
            }
        }
    });
    assert_eq!(allocations, 0, "a link query allocated");
    assert!(contacts > 200, "only {contacts} contacts");
}

/// A box against a cylinder (GJK, then parry's EPA, whose buffers are reused per thread)
/// over 3 000 random proportions and poses, shallow to deep, none of them among those
/// `prepare_thread` grows the buffers with. EPA's buffers only grow, each by doubling, so a
/// thread allocates a bounded number of times over its whole life. Seen: 5 allocations on the
/// first pass; the bound is 8, two doublings of each of EPA's four buffers (vertices, faces,
/// silhouette, heap) past what `prepare_thread` left. Repeating the same 3 000 queries must
/// allocate nothing.
#[test]
fn box_cylinder_queries_allocate_only_while_the_buffers_grow() {
    use rand::{Rng, SeedableRng};
    mrimp_contact::prepare_thread();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let mut cases = Vec::new();
    for _ in 0..3000 {
        let half_extents = Vector3::from_fn(|_, _| rng.random_range(0.02..0.6));
        let env = EnvShape::cuboid(half_extents, Isometry3::identity()).expect("valid");
        let shape = LinkShape::new(
            LinkGeometry::Cylinder {
                half_height: rng.random_range(0.01..0.5),
                radius: rng.random_range(0.01..0.3),
            },
            Isometry3::identity(),
        )
        .expect("valid");
        let rotation = UnitQuaternion::from_euler_angles(
            rng.random_range(-3.2..3.2),
            rng.random_range(-1.6..1.6),
            rng.random_range(-3.2..3.2),
        );
        let centre = half_extents.map(|h| h * rng.random_range(-1.5..1.5));
        cases.push((env, shape, Isometry3::from_parts(centre.into(), rotation)));
    }
    let mut contacts = 0;
    let first_pass = count(|| {
        for (env, shape, pose) in &cases {
            if let Ok(Some(_)) = link_contact(env, shape, pose) {
                contacts += 1;
            }
        }
    });
    assert!(
        first_pass <= 8,
        "{first_pass} allocations on the first pass"
    );
    let repeated = count(|| {
        for (env, shape, pose) in &cases {
            let _ = link_contact(env, shape, pose);
        }
    });
    assert_eq!(repeated, 0, "a repeated box-cylinder query allocated");
    assert!(contacts > 1000, "only {contacts} contacts");
}
