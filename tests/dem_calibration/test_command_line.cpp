// suffusion-dem end to end: exit codes (0 ok, 2 bad usage or input), outputs with the contract's
// columns and keys.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/wait.h>

namespace {
const std::string exe = SUFFUSION_DEM_EXECUTABLE;

int run(const std::string& arguments) {
  const int status = std::system((exe + " " + arguments + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string dir() { return ::testing::TempDir(); }

std::string first_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}
}  // namespace

TEST(CommandLine, HelpAndVersion) {
  EXPECT_EQ(run("--help"), 0);
  EXPECT_EQ(run("--version"), 0);
  EXPECT_EQ(run("pack --help"), 0);
}

TEST(CommandLine, BadUsageExitsTwo) {
  EXPECT_EQ(run(""), 2);
  EXPECT_EQ(run("frobnicate"), 2);
  EXPECT_EQ(run("pack --n 10"), 2);                        // no --out
  EXPECT_EQ(run("pack --n -5 --out " + dir() + "x"), 2);  // out of range
  EXPECT_EQ(run("pack --n 10 --out /no/such/dir/x.pack"), 2);
  EXPECT_EQ(run("triaxial --in " + dir() + "missing.pack --out " + dir() + "t.csv"), 2);
  {
    std::ofstream(dir() + "garbage.pack") << "not a checkpoint";
  }
  EXPECT_EQ(run("triaxial --in " + dir() + "garbage.pack --out " + dir() + "t.csv"), 2);
  EXPECT_EQ(run("triaxial --in " + dir() + "garbage.pack --out " + dir() + "t.csv --p3 abc"), 2);
}

TEST(CommandLine, PackTriaxialErodeOutputs) {
  const std::string pack = dir() + "cli.pack";
  ASSERT_EQ(run("pack --n 150 --seed 2 --out " + pack + " --summary " + dir() + "pack.json"), 0);
  EXPECT_EQ(run("erode --in " + pack + " --eta 0 --criterion sideways --fe-max 0.01 --out " + dir() + "e.csv"), 2);
  ASSERT_EQ(run("triaxial --in " + pack + " --p3 1e5 --axial-strain 0.01 --inertial-number 1e-2 --out " + dir() +
                "t.csv --summary " + dir() + "t.json"),
            0);
  EXPECT_EQ(first_line(dir() + "t.csv").rfind("step,time,eps_axial,eps_vol,p,q,eta,porosity,coordination,fe,unbalanced", 0), 0u);
  std::ifstream summary(dir() + "t.json");
  const std::string text((std::istreambuf_iterator<char>(summary)), std::istreambuf_iterator<char>());
  for (const char* key : {"n_particles", "porosity", "coordination", "peak_eta", "peak_friction_deg", "final_eta",
                          "failed", "fe_at_failure", "steps", "wall_seconds", "us_per_particle_step"})
    EXPECT_NE(text.find(std::string("\"") + key + "\""), std::string::npos) << key;
  EXPECT_EQ(text.find("NaN"), std::string::npos);
  ASSERT_EQ(run("erode --in " + pack + " --eta 0 --criterion size-load --fe-max 0.005 --out " + dir() +
                "e.csv --summary " + dir() + "e.json"),
            0);
  EXPECT_EQ(first_line(dir() + "e.csv").rfind("step,time,eps_axial", 0), 0u);
  // VTK snapshots.
  ASSERT_EQ(run("triaxial --in " + pack + " --axial-strain 0.002 --inertial-number 1e-2 --out " + dir() +
                "v.csv --vtk " + dir() + "vtk"),
            0);
  std::ifstream vtu(dir() + "vtk/particles_000_initial.vtu");
  ASSERT_TRUE(vtu.good());
  const std::string head((std::istreambuf_iterator<char>(vtu)), std::istreambuf_iterator<char>());
  EXPECT_NE(head.find("NumberOfPoints=\"150\""), std::string::npos);
  EXPECT_NE(head.find("Name=\"mp\""), std::string::npos);
  // No partial file left behind.
  std::ifstream part(dir() + "e.csv.partial");
  EXPECT_FALSE(part.good());
}
