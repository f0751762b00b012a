//! The joint path a learned sub-movement describes in phase space: at phase x = q'_1, the
//! position q_hat (x and the splines f_i, eq. 8) and the acceleration qdd_hat along the learned
//! portrait (eqs. 5-7 with qd'_1^2 = 2 E_1, eq. 10). The fit and the controller both read it.
use super::pstf::Pstf;
use super::spline::Splines;
use crate::robot::Vec7;

/// q_hat and qdd_hat at phase x (eqs. 5-7 along the learned portrait).
pub fn path_point(pstf: &Pstf, sp: &Splines, x: f64) -> (Vec7, Vec7) {
    let (qhat, _, qdd) = path_state(pstf, sp, x);
    (qhat, qdd)
}

/// q_hat, the slopes f_i'(x) and qdd_hat at phase x, from one evaluation of the splines.
pub fn path_state(pstf: &Pstf, sp: &Splines, x: f64) -> (Vec7, [f64; 6], Vec7) {
    path_state_with(sp, x, pstf.energy(x), pstf.accel(x))
}

/// [`path_state`] with the phase's energy `e` = qd'_1^2 / 2 [rad^2/s^2] and acceleration `a1` =
/// qdd'_1 [rad/s^2] at x given (a portrait other than a [`Pstf`]'s).
pub fn path_state_with(sp: &Splines, x: f64, e: f64, a1: f64) -> (Vec7, [f64; 6], Vec7) {
    let mut qhat = Vec7::zeros();
    let mut slopes = [0.0; 6];
    let mut qdd = Vec7::zeros();
    qhat[0] = x;
    qdd[0] = a1;
    for i in 0..6 {
        let [f, df, ddf] = sp.eval(i, x);
        qhat[i + 1] = f;
        slopes[i] = df;
        qdd[i + 1] = ddf * 2.0 * e + df * a1;
    }
    (qhat, slopes, qdd)
}
