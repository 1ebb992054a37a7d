//! Grad's moment method for the sheared gas (simple shear, planar Couette LTu states)
//! and for an impurity in it.
