// The verbs of the `iface` command; each takes the arguments after the verb.
#pragma once

namespace iface::cli {
int runCheck(int argc, char** argv);
int runFmt(int argc, char** argv);
int runInfo(int argc, char** argv);
int runExtract(int argc, char** argv);
int runRig(int argc, char** argv);
int runPose(int argc, char** argv);
int runRefine(int argc, char** argv);
int runImportTri(int argc, char** argv);
int runWeights(int argc, char** argv);
int runLive(int argc, char** argv);
int runConvert(int argc, char** argv);
int runBake(int argc, char** argv);
int runRender(int argc, char** argv);
int runSheet(int argc, char** argv);
int runLipsync(int argc, char** argv);
int runStudio(int argc, char** argv);
}  // namespace iface::cli
