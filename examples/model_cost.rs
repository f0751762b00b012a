//! What building a rig costs, by part: the YuMi's URDF read into our model (the first time and
//! then from the process's copy), MuJoCo's model compiled from the MJCF, and a whole rig (MuJoCo
//! with the payload and our models of both arms). `cargo run --release --example model_cost`.
use std::time::Instant;

fn per_call(n: usize, mut f: impl FnMut()) -> f64 {
    let t = Instant::now();
    for _ in 0..n {
        f();
    }
    t.elapsed().as_secs_f64() * 1e3 / n as f64
}

fn main() {
    let n = 50;
    let path = psm::robot::model::YUMI_URDF;
    let chain = psm::Arm::Right.chain();
    let read = per_call(n, || drop(psm::Model::from_urdf_file(path, &chain).unwrap()));
    let copied = per_call(n, || drop(psm::Model::yumi(psm::Arm::Right).unwrap()));
    let sim = per_call(n, || drop(psm::mujoco::sim::Sim::yumi().unwrap()));
    let rig = per_call(n, || drop(psm::closed_loop::Rig::yumi(psm::Arm::Right, psm::Payload::new(1.0)).unwrap()));
    println!("the URDF read into a model:      {read:.3} ms");
    println!("Model::yumi (the process's copy): {copied:.3} ms");
    println!("Sim::yumi (MJCF compiled):        {sim:.3} ms");
    println!("Rig::yumi (a whole rig):          {rig:.3} ms");
}
