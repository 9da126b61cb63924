// hemoscale — modules/contact_morse/contact_morse.hpp
/// \file
/// \brief Morse contact (the paper's eqn:Morse, repulsive branch) between Langevin particles and
/// the walls, particles and RBC membranes, membranes and each other, and membranes and the walls.
///
/// Phase Forces: evaluates every active pair and publishes `<name>.particle_force` and
/// `<name>.vertex_force` (core/entity_forces.hpp: force and the positive-semidefinite stiffness
/// k_n n n^T per entity) that the particle and membrane modules add to their conservative forces
/// in their own Forces phase; the declared accesses (access()) make the scheduler run this module
/// first, and declare its read of the positions as a lag (they are integrated later in the step).
/// Particle-cell and cell-cell distances are signed distances to the closed triangulated cells
/// (closest point on the nearest triangle from a cell list; sign from the angle-weighted
/// pseudonormal of the closest feature); the reaction goes to the triangle's vertices with the
/// closest point's barycentric weights. Pairs the scene does not have are not built.
#pragma once
#include "kernels.hpp"
#include "surface.hpp"

#include "core/context.hpp"
#include "core/decomposition.hpp"
#include "core/entity_forces.hpp"
#include "core/module.hpp"
#include "core/seams.hpp"

#include <memory>
#include <string>
#include <vector>

namespace hemoscale {
class Registry;
void register_contact_morse(Registry& r);
} // namespace hemoscale

namespace hemoscale::contact_morse {

/// What one evaluation found (SI; distances are signed: negative inside a cell or the wall).
struct ContactStats {
    double min_particle_wall = 1e300, min_particle_cell = 1e300, min_cell_cell = 1e300, min_cell_wall = 1e300;
    long particle_wall = 0, particle_cell = 0, cell_cell = 0, cell_wall = 0; ///< pairs inside r0
    long cell_self = 0;   ///< of cell_cell: vertices against their own membrane's opposite sheet
    double energy = 0.0;  ///< total contact energy (J), summed in entity order
};

class ContactMorse final : public Module {
public:
    static constexpr int max_cells_per_point = 4; ///< cells one point may touch at once
    static ParameterSchema schema();
    ContactMorse(const std::string& name, const Parameters& p, const Domain& domain);

    std::string type() const override { return "contact_morse"; }
    std::vector<FieldDecl> provides() const override;
    std::vector<FieldDecl> needs() const override;
    std::vector<Phase> phases() const override { return {Phase::Forces}; }
    std::vector<Access> access() const override;
    void setup(Context& ctx) override;
    void connect(Context& ctx) override;
    void run(Phase phase, const StepInfo& step) override;
    void report(Report& r) const override;
    void diagnostics(std::vector<std::pair<std::string, double>>& values, std::vector<std::string>& units) override;
    double work_per_step() const override { return 0.0; }
    /// ~1.06 us per membrane vertex and step on 2 threads (the 20-cell tube of docs/scenes.md); the
    /// particles' share is small beside it.
    double nominal_step_seconds() const override { return sm_ ? 1.06e-6 * double(sm_->nv) : 0.0; }

    // For tests and benchmarks.
    /// Evaluate all active pairs at the current positions (also what Forces runs).
    void evaluate(long step = -1);
    /// Pair counts, minimum distances and energy of the last evaluation (collective when the
    /// particles are distributed: their part is gathered by particle id).
    const ContactStats& stats();
    const EntityForces& particle_forces() const { return pforce_; }  ///< lattice units
    const EntityForces& vertex_forces() const { return vforce_; }    ///< lattice units
    /// Tests: false publishes no Ku (each vertex linearised against the lab frame, the former scheme).
    void set_galilean_contact(bool on) { galilean_contact_ = on; }
    /// Particles whose centre lies inside a cell (winding number > 1/2; host, bounding-box filtered).
    long particles_inside() const;
    const Surface* surface() const { return surface_.get(); }
    Morse particle_wall() const { return pw_; }
    Morse particle_cell() const { return pc_; }
    Morse cell_cell() const { return cc_; }
    Morse cell_wall() const { return cw_; }
    std::vector<std::string> active_pairs() const;
    long evaluations() const { return evaluations_; } ///< point-surface / point-wall tests of the last call on this rank

private:
    bool has_walls() const { return domain_.shape() != Shape::Box; }
    Parameters params_;
    const Domain domain_;
    std::string particles_, membrane_;
    bool on_pw_ = false, on_pc_ = false, on_cc_ = false, on_cw_ = false; ///< requested (deck + scene)
    double gap_pw_ = 0, gap_pc_ = 0, depth_[4] = {0, 0, 0, 0};
    bool self_ = true;        ///< cell_cell.self: vertices also against their own membrane's opposite sheet
    bool transmitted_ = true; ///< particle_cell.reaction: the membrane gets what the particle's step transmits
    void transmit_particle_reactions(const SurfaceQuery& q); ///< pcl_'s F and k -> what an overdamped particle's step passes on
    Morse pw_, pc_, cc_, cw_;
    Wall wall_;
    double kT_ = 0, dx_ = 0, dt_ = 0, fscale_ = 1, kscale_ = 1, zeta_si_ = 0, radius_si_ = 0, bin_size_ = 0, depth_in_ = 0;
    std::array<double, 3> origin_{0, 0, 0};
    const PointSet* pf_ = nullptr;
    const SurfaceMesh* sm_ = nullptr;
    Vec3View xsi_;                   ///< vertex positions in SI (m), from the lattice-unit mesh
    bool have_cells_ = false, setup_done_ = false;
    std::unique_ptr<Surface> surface_;
    EntityForces pforce_, vforce_;
    // Contacts of each query point with cells (capacity max_cells_per_point): triangle, weights,
    // force on the point (N), stiffness k_n (N/m) and normal, for the barycentric reactions.
    struct ContactList {
        Kokkos::View<int*> count;
        Kokkos::View<int**> tri;
        Kokkos::View<double** [3]> w, F, m;
        Kokkos::View<double**> k;
        /// Particle lists: m . v_p, the particle's noise-free velocity over its step along the contact
        /// normal (dx/dt): the corners' partner velocity (EntityForces::Ku).
        Kokkos::View<double**> s;
        void resize(long n);
    };
    ContactList pcl_, vcl_;
    /// Adds vertex i's cell-cell contacts' K_c u_c to vforce_.Ku (SI stiffness x lattice velocity).
    void partner_velocities(const SurfaceQuery& q, const ContactList& L, long i);
    /// Adds a particle contact's K_c u_c to its triangle's corners in vforce_.Ku: the partner is the
    /// particle, moving at s = m . v_p along the normal (k SI, s and the vertex velocities dx/dt).
    void particle_partner_ku(const SurfaceQuery& q, int t, const double w[3], double k, const double m[3], double s);
    bool galilean_contact_ = true; ///< tests: false leaves Ku empty (the lab-frame linearisation)
    Kokkos::View<double*> pe_, ve_; ///< energy per particle / vertex (J)
    Kokkos::View<double* [2]> prmin_, vrmin_; ///< wall and nearest-cell distance per point (m)
    Kokkos::View<int*> vcell_;      ///< owning cell of each vertex
    ContactStats stats_;
    ContactStats vstats_;          ///< the cells' own part (vertex contacts) of the last evaluation
    long seen_version_ = -1;       ///< SurfaceMesh::position_version the surface was built from
    void merge_vertex_stats();
    bool particle_stats_pending_ = false; ///< distributed particles: their stats not yet gathered
    std::vector<double> prec_;           ///< per particle at the last evaluation: id, energy, distances, contacts
    SlabDecomposition dec_;
    void gather_particle_stats();
    void update_cell_positions();
    /// Particle-wall and particle-cell forces; true when a point touches too many cells.
    bool evaluate_particles(const SurfaceQuery& q, long step);
    /// Cell-wall and cell-cell forces plus the particle-cell reactions (then scaled to lattice units).
    bool evaluate_vertices(const SurfaceQuery& q, long step, bool moved = true);
    /// The cells whose vertices this rank queries (even_share of the replicated cells; all on one rank).
    std::pair<long, long> share_cells_{0, 0};
    ContactStats share_stats_;     ///< cell-wall minimum, cell-cell minimum and wall count over all vertices
    /// After the share's vertex queries: reduce its stats and, on several ranks, gather every
    /// vertex's own contacts (force, stiffness, energy, cell-cell list) in vertex order.
    void gather_vertex_contacts(long v0, long v1);
    Kokkos::View<double* [3]> vf_own_;  ///< each vertex's own contact force and stiffness (SI), kept
    Kokkos::View<double* [6]> vk_own_;  ///< while the published positions stand
    /// The barycentric reactions of point i's contacts in L on vertex forces (SI).
    void react_list(const SurfaceQuery& q, const ContactList& L, long i);
    /// Reactions of the particle-cell contacts, gathered by particle id when distributed.
    void particle_cell_reactions(const SurfaceQuery& q, bool ku);
    long evaluations_ = 0;
};

} // namespace hemoscale::contact_morse
