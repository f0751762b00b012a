//! The control step allocates nothing: 1,000 steps after warm-up of the whole loop body of
//! `closed_loop::run` (read the state from MuJoCo, the PSM's eq. 9 command, the computed-torque
//! law with our RNEA, the other arm's hold, the motor commands, `mj_step`) make no heap
//! allocation, counted by a global allocator. MuJoCo's own arena is not Rust's heap; it is
//! allocated once when the data is made.
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use psm::closed_loop::{computed_torque, hold_torque, Policy, PsmPolicy};
use psm::correspondence::{correspond, Options};
use psm::robot::model::{Arm, Model, Payload};
use psm::phase_space::{fit::algorithm2::fit, config::PsmConfig}; use psm::robot::Vec7;
use psm::mujoco::sim::Sim;
use psm::demo::synthetic::{HumanArm, Motion};
use psm::Data;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn a_thousand_control_steps_allocate_nothing() {
    let arm = Arm::Right;
    let payload = Payload::new(1.0);
    let d = HumanArm::default().demonstrate(Motion::Scaption, arm).unwrap();
    let model = Model::yumi(arm).unwrap().with_payload(payload).unwrap();
    let other_model = Model::yumi(Arm::Left).unwrap();
    let c = correspond(&model, &d, &Options::default());
    let (psm, _) = fit(&model, &c.t, &c.q, &PsmConfig::scaption().with_payload(1.0)).unwrap();
    let mut policy = PsmPolicy { controller: psm.controller(), duration: d.duration() };
    let mut sim = Sim::yumi().unwrap();
    sim.set_payload(arm, payload).unwrap();
    sim.data.reset_keyframe(0).unwrap();
    let (q0, qd0) = psm.start_state();
    sim.set_arm_state(arm, q0.as_slice(), qd0.as_slice()).unwrap();
    let home = sim.arm_q(Arm::Left);
    let effort: [f64; 7] = std::array::from_fn(|j| model.joints[j].effort);
    let (mut data, mut other_data) = (Data::new(&model), Data::new(&other_model));
    let g_home: [f64; 7] = psm::robot::rnea::gravity(&other_model, &mut other_data, &home).unwrap().try_into().unwrap();
    let dt = sim.model().opt().timestep;
    let mut step = |k: usize, sim: &mut Sim| {
        let q = Vec7::from(sim.arm_q(arm));
        let qd = Vec7::from(sim.arm_qd(arm));
        let (qdd, _) = policy.command(k as f64 * dt, &q, &qd);
        let s = computed_torque(&model, &mut data, &q, &qd, &qdd, true, &effort);
        sim.set_arm_ctrl(arm, s.tau.as_slice()).unwrap();
        let hold = hold_torque(&g_home, &sim.arm_q(Arm::Left), &sim.arm_qd(Arm::Left), &home);
        sim.set_arm_ctrl(Arm::Left, &hold).unwrap();
        sim.data.step();
        s.tau
    };
    for k in 0..50 {
        step(k, &mut sim);
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let mut last = Vec7::zeros();
    for k in 50..1050 {
        last = step(k, &mut sim);
    }
    let during = ALLOCATIONS.load(Ordering::Relaxed) - before;
    assert!(last.iter().all(|v| v.is_finite()) && last.norm() > 0.0, "the loop ran");
    assert_eq!(during, 0, "{during} heap allocations in 1,000 control steps");
}
