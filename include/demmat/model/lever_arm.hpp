#pragma once
// The lever arm of a contact force about a sphere's centre: |d_cij| = R_i - f h_ij.
//   f = 1/2: the contact point in the middle of the overlap, eq 5 (the paper, the default);
//   f = 0:   the undeformed radius R_i, as LAMMPS, LIGGGHTS and most codes use.
// The rule is a number, not a type: R - 0.5 h with 0.5 read from here is the paper's value to
// the last bit (the product is exact), so the choice costs no instantiation of the force loop.
// The geometry (sim/contact_pass.hpp) calls of() for the arms of eqs 6-8 and 32 alike, so the
// contact velocity and the torque always use the same arm.
namespace demmat {

struct LeverArm {
    double overlap_fraction = 0.5;
    double of(double radius, double overlap) const { return radius - overlap_fraction * overlap; }
};

}  // namespace demmat
