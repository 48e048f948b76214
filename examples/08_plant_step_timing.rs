//! Timing of one 1 ms plant step over a 5 s closed-loop-like run (joint PD + gravity compensation
//! tracking sinusoids): median / mean / p99 / max µs and heap operations per step, for the rapier plant at
//! 1 / 4 / 8 / 16 substeps and for its peer, one RK4 step of the model's ABA (what an exact plant
//! does), measured side by side in one run.
//!
//! `cargo run --release --example 08_plant_step_timing`

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use nalgebra::SVector;
use otg_servo::model::{Data, Model, aba, generalized_gravity};
use otg_servo::plant::{Plant, RapierConfig, RapierPlant};

struct Counting;
static OPS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        OPS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        OPS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

type V7 = SVector<f64, 7>;
const STEPS: usize = 5000;

struct Stats {
    mean: f64,
    p50: f64,
    p99: f64,
    max: f64,
    allocs: f64,
}

fn stats(mut us: Vec<f64>, allocs: usize) -> Stats {
    us.sort_by(|a, b| a.total_cmp(b));
    let n = us.len();
    Stats {
        mean: us.iter().sum::<f64>() / n as f64,
        p50: us[n / 2],
        p99: us[(n * 99 / 100).min(n - 1)],
        max: us[n - 1],
        allocs: allocs as f64 / n as f64,
    }
}

fn main() -> anyhow::Result<()> {
    let model = Model::from_urdf(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/kuka_lwr4/kuka_lwr4.urdf"
    ))?;
    let mut data = Data::new(&model);
    let q_mid = V7::from_column_slice(&[0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]);
    let kp = V7::from_column_slice(&[400.0, 400.0, 200.0, 200.0, 50.0, 20.0, 5.0]);
    let kd = V7::from_column_slice(&[20.0, 20.0, 10.0, 10.0, 2.0, 0.5, 0.05]);
    let mut law = |q: &V7, v: &V7, t: f64| -> anyhow::Result<V7> {
        let w = 2.0 * std::f64::consts::PI * 0.5;
        let qd = q_mid + V7::repeat(0.3 * (w * t).sin());
        let g = V7::from_column_slice(
            generalized_gravity(&model, &mut data, q.as_slice())
                .map_err(|e| anyhow::anyhow!("{e}"))?
                .as_slice(),
        );
        Ok(g + kp.component_mul(&(qd - q)) - kd.component_mul(v))
    };

    let mut rows = Vec::new();
    for substeps in [1usize, 4, 8, 16] {
        let config = RapierConfig::<7> {
            substeps,
            ..RapierConfig::default()
        };
        let mut plant = RapierPlant::<7>::new(&model, config, &q_mid, &V7::zeros())?;
        let mut us = Vec::with_capacity(STEPS);
        let mut allocs = 0;
        for k in 0..STEPS {
            let m = plant.measurement();
            let tau = law(&m.q, &m.v, k as f64 * 1e-3)?;
            let a0 = OPS.load(Ordering::Relaxed);
            let t0 = Instant::now();
            plant.command(&tau);
            plant.step();
            us.push(t0.elapsed().as_secs_f64() * 1e6);
            allocs += OPS.load(Ordering::Relaxed) - a0;
        }
        rows.push((format!("rapier, {substeps} substeps"), stats(us, allocs)));
    }

    // Peer: the model's ABA + one RK4 step per ms.
    let mut data2 = Data::new(&model);
    let (mut q, mut v) = (q_mid, V7::zeros());
    let mut us = Vec::with_capacity(STEPS);
    let mut allocs = 0;
    for k in 0..STEPS {
        let tau = law(&q, &v, k as f64 * 1e-3)?;
        let a0 = OPS.load(Ordering::Relaxed);
        let t0 = Instant::now();
        let h = 1e-3;
        let mut acc = |q: &V7, v: &V7| -> anyhow::Result<V7> {
            Ok(V7::from_column_slice(
                aba(
                    &model,
                    &mut data2,
                    q.as_slice(),
                    v.as_slice(),
                    tau.as_slice(),
                )
                .map_err(|e| anyhow::anyhow!("{e}"))?
                .as_slice(),
            ))
        };
        let a1 = acc(&q, &v)?;
        let (q2, v2) = (q + v * (h / 2.0), v + a1 * (h / 2.0));
        let a2 = acc(&q2, &v2)?;
        let (q3, v3) = (q + v2 * (h / 2.0), v + a2 * (h / 2.0));
        let a3 = acc(&q3, &v3)?;
        let (q4, v4) = (q + v3 * h, v + a3 * h);
        let a4 = acc(&q4, &v4)?;
        q += (v + v2 * 2.0 + v3 * 2.0 + v4) * (h / 6.0);
        v += (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0);
        us.push(t0.elapsed().as_secs_f64() * 1e6);
        allocs += OPS.load(Ordering::Relaxed) - a0;
    }
    let peer = stats(us, allocs);
    let peer_p50 = peer.p50;
    rows.push(("model ABA + RK4 (peer)".to_owned(), peer));

    println!("one 1 ms plant step, {STEPS} steps of a PD + g tracking run (LWR IV, 7 DOF)");
    println!(
        "| plant | median µs | mean µs | p99 µs | max µs | heap ops / step | median / peer |\n|---|---|---|---|---|---|---|"
    );
    for (name, s) in &rows {
        println!(
            "| {name} | {:.1} | {:.1} | {:.1} | {:.1} | {:.0} | {:.1}× |",
            s.p50,
            s.mean,
            s.p99,
            s.max,
            s.allocs,
            s.p50 / peer_p50
        );
    }
    Ok(())
}
