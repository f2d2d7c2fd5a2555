//! Cost of one ball/pocket contact query, one thread: the reference pocket as made and a pocket
//! worn by the reference run (`meshes/reference/worn-pocket.obj`, 0.32 mm deep scars), for
//! balls touching the wall anywhere (1 um of overlap, at random triangles) and for balls
//! clear of it, with the contact normal by the nearest point and by the soft-min (the
//! scenario's default). Also the cost of building a query (once per mesh per epoch).
//!
//! `cargo bench --bench pocket_query`

mod common;

use cagewear::geometry::mesh::{self, Mesh};
use cagewear::geometry::queries::{PocketAxis, PocketQuery};
use cagewear::scenario::{PocketContactNormal, PocketShape};
use std::time::Instant;

/// A small deterministic generator (no dependency for a benchmark's sampling).
struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Ball centres touching the wall at random triangles' centroids with `overlap` (m), along
/// their normals (which point into the cavity).
fn touching(m: &Mesh, radius: f64, overlap: f64, n: usize, rng: &mut Lcg) -> Vec<[f64; 3]> {
    (0..n)
        .map(|_| {
            let t = (rng.uniform() * m.triangles.len() as f64) as usize % m.triangles.len();
            let (c, normal) = (m.centroid(t), m.normal(t));
            (c + normal * (radius - overlap)).into()
        })
        .collect()
}

fn time_queries(q: &PocketQuery, centres: &[[f64; 3]], radius: f64) -> (f64, f64) {
    let rounds = 20;
    let mut found = 0usize;
    let start = Instant::now();
    for _ in 0..rounds {
        for c in centres {
            found += std::hint::black_box(q.contacts(*c, radius)).len();
        }
    }
    let calls = (rounds * centres.len()) as f64;
    (
        start.elapsed().as_secs_f64() * 1e9 / calls,
        found as f64 / calls,
    )
}

fn main() {
    let model = common::reference(&[]);
    let radius = 0.5 * model.balls.diameter;
    let axis = PocketAxis::for_shape(PocketShape::Cylindrical);
    let meshes = [
        (
            "as made",
            mesh::read_obj(common::repo("meshes/reference/pocket.obj")).expect("pocket mesh"),
        ),
        (
            "worn (reference run, epoch 48)",
            mesh::read_obj(common::repo("meshes/reference/worn-pocket.obj")).expect("worn mesh"),
        ),
    ];
    println!("pocket query cost, one thread (ns per contacts() call):");
    for (name, m) in &meshes {
        let start = Instant::now();
        let builds = 5;
        for _ in 0..builds {
            std::hint::black_box(PocketQuery::new(m, axis).expect("query"));
        }
        let build_ms = start.elapsed().as_secs_f64() * 1e3 / builds as f64;
        let mut rng = Lcg(7);
        let touch = touching(m, radius, 1e-6, 20_000, &mut rng);
        // Clear: the same centres drawn 20 um back from the wall.
        let clear = touching(m, radius, -20e-6, 20_000, &mut rng);
        println!("  {name}, build: {build_ms:.1} ms");
        for (normal_name, normal) in [
            ("nearest point", PocketContactNormal::NearestPoint),
            ("soft-min", PocketContactNormal::SoftNearest),
        ] {
            let q = PocketQuery::new(m, axis)
                .expect("query")
                .with_normal(normal);
            let (ns_touch, contacts) = time_queries(&q, &touch, radius);
            let (ns_clear, _) = time_queries(&q, &clear, radius);
            println!(
                "    {normal_name:<14} touching: {ns_touch:>7.0} ns ({contacts:.2} contacts a call)   20 um clear: {ns_clear:>6.0} ns"
            );
        }
    }
}
