use dynsimp_codegen::harmonic::Split;
fn main() {
    for split in [Split::Paper, Split::Velocity] {
        for (kt, kp) in [(0.03, 0.01), (0.05, 0.05)] {
            let g = dynsimp_codegen::Builder::new("robots/kuka_kr500_2mt.toml")
                .kt(kt)
                .kp(kp)
                .split(split)
                .cargo_metadata(false)
                .generate_code()
                .unwrap();
            let o = &g.emitted.simplified_ops();
            let f = g.emitted.full_ops().unwrap();
            eprintln!(
                "{split} kt={kt} kp={kp}: M {} H {} tau {} | full M {} H {} tau {}",
                o.mass_matrix.total(),
                o.h_vector.total(),
                o.torque.total(),
                f.mass_matrix.total(),
                f.h_vector.total(),
                f.torque.total()
            );
        }
    }
    dynsimp_codegen::Builder::new("robots/kuka_kr500_2mt.toml")
        .cargo_metadata(false)
        .out_dir("/tmp/gen")
        .generate()
        .unwrap();
}
