//! CRBA, the composite rigid-body algorithm (Featherstone 2008, table 6.2): the joint-space
//! mass matrix M(q), armature on its diagonal.
use nalgebra::DMatrix;

use crate::error::{check_vector, InputError};
use crate::robot::data::Data;
use crate::robot::fk::forward_kinematics_unchecked;
use crate::robot::model::Model;
use crate::robot::spatial::MotionVector;

/// M(q) [kg m^2] (`nv x nv`, symmetric) for joint angles `q` [rad]. Runs FK; the result is
/// also in `data.mass_matrix`.
pub fn mass_matrix<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>, InputError> {
    check_vector("q", q, model.nv())?;
    forward_kinematics_unchecked(model, data, q);
    crba_after_fk(model, data);
    Ok(&data.mass_matrix)
}

pub(crate) fn crba_after_fk(model: &Model, data: &mut Data) {
    let nv = model.nv();
    for i in 0..nv {
        data.composite[i] = *model.body_inertia(i);
    }
    for i in (0..nv).rev() {
        if let Some(p) = model.parent[i] {
            let c = data.composite[i].to_parent(&data.rel_pose[i]);
            data.composite[p] = data.composite[p].combine(&c);
        }
    }
    for i in 0..nv {
        let s = MotionVector { ang: model.axis[i], lin: nalgebra::Vector3::zeros() };
        let mut f = data.composite[i].apply(&s);
        data.mass_matrix[(i, i)] = model.axis[i].dot(&f.ang) + model.armature[i];
        let mut j = i;
        while let Some(p) = model.parent[j] {
            f = data.rel_pose[j].force_to_parent(&f);
            j = p;
            let mij = model.axis[j].dot(&f.ang);
            data.mass_matrix[(i, j)] = mij;
            data.mass_matrix[(j, i)] = mij;
        }
    }
}
