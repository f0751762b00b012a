//! The control step allocates nothing: 1,000 steps after warm-up of `closed_loop::Loop::step`,
//! the step `closed_loop::run` takes (read the state from MuJoCo, the PSM's eq. 9 command, the
//! computed-torque law with our RNEA, the other arm's hold, the motor commands), each followed
//! by `mj_step`, make no heap allocation, counted by a global allocator. MuJoCo's own arena is not Rust's heap; it is
//! allocated once when the data is made.
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use psm::closed_loop::{Loop, PsmPolicy, Rig, RunOptions};
use psm::correspondence::{correspond, Options};
use psm::demo::synthetic::{HumanArm, Motion};
use psm::phase_space::config::PsmConfig;
use psm::phase_space::fit::algorithm2::fit;
use psm::robot::model::{Arm, Payload};
use psm::robot::Vec7;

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
    let mut rig = Rig::yumi(arm, payload).unwrap();
    let c = correspond(&rig.model, &d, &Options::default());
    let (psm, _) = fit(&rig.model, &c.t, &c.q, &PsmConfig::scaption().with_payload(1.0)).unwrap();
    let mut policy = PsmPolicy { controller: psm.controller(), duration: d.duration() };
    let (q0, qd0) = psm.start_state();
    let opts = RunOptions::default();
    // The loop of `closed_loop::run` without its recording: the real step, then mj_step.
    let mut lp = Loop::start(&mut rig, &q0, &qd0);
    let dt = rig.sim.model().opt().timestep;
    let mut step = |k: usize, rig: &mut Rig| {
        let s = lp.step(rig, &mut policy, k as f64 * dt, &opts).expect("a finite run");
        rig.sim.data.step();
        s.torque.tau
    };
    for k in 0..50 {
        step(k, &mut rig);
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let mut last = Vec7::zeros();
    for k in 50..1050 {
        last = step(k, &mut rig);
    }
    let during = ALLOCATIONS.load(Ordering::Relaxed) - before;
    assert!(last.iter().all(|v| v.is_finite()) && last.norm() > 0.0, "the loop ran");
    assert_eq!(during, 0, "{during} heap allocations in 1,000 control steps");
}
