//! Airfoils, the wing's geometry (MODELS §5), and the inertia of simple solids.

pub mod airfoil;
pub mod wing;

/// Inertia tensor of a solid cuboid about its own centre, edges along the body axes.
pub fn cuboid_inertia(mass_kg: f64, [lx, ly, lz]: [f64; 3]) -> [[f64; 3]; 3] {
    let k = mass_kg / 12.0;
    [
        [k * (ly * ly + lz * lz), 0.0, 0.0],
        [0.0, k * (lx * lx + lz * lz), 0.0],
        [0.0, 0.0, k * (lx * lx + ly * ly)],
    ]
}
