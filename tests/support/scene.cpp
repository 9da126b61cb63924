// hemoscale — tests/support/scene.cpp
#include "tests/support/scene.hpp"

#include "drivers/register_all.hpp"

#include <mpi.h>
#include <unistd.h>

#include <filesystem>

namespace hemoscale::test_support {

namespace fs = std::filesystem;

std::string shared_temp_dir(const std::string& prefix)
{
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    std::string name;
    if (rank == 0) {
        static int counter = 0;
        name = (fs::temp_directory_path() /
                (prefix + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++)))
                   .string();
        fs::remove_all(name);
    }
    int len = static_cast<int>(name.size());
    MPI_Bcast(&len, 1, MPI_INT, 0, MPI_COMM_WORLD);
    name.resize(static_cast<size_t>(len));
    MPI_Bcast(name.data(), len, MPI_CHAR, 0, MPI_COMM_WORLD);
    return name;
}

SceneRun::SceneRun(const std::string& text, const std::string& out_name, bool setup, const std::string& file)
{
    register_all(reg);
    deck = std::make_unique<Deck>(Deck::from_string(text, file));
    RunOptions o;
    o.progress = false;
    o.out_dir = (fs::temp_directory_path() / out_name).string();
    sim = std::make_unique<Simulation>(*deck, reg, MPI_COMM_WORLD, o);
    if (setup) sim->setup();
}

} // namespace hemoscale::test_support
