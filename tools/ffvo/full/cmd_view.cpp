// ffvo view: the window backend (GLFW) on the same inputs and renderer as ffvo render.
#include "command.h"

namespace ffvo::cli {

int render_or_view(int argc, char** argv, bool window);  // cmd_render.cpp

namespace {
int cmd_view(int argc, char** argv) { return render_or_view(argc, argv, true); }
}  // namespace

}  // namespace ffvo::cli

FFVO_COMMAND(view, "interactive window on a point cloud and trajectories (needs an X server)", ffvo::cli::cmd_view);
