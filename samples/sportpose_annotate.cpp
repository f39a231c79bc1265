// This file is part of sportpose. `sportpose_annotate`: the interactive annotator (OpenCV highgui). Mark the
// floor, the players' key-points and the balls of a clip, see the fit live, save the scene and its
// reconstruction. The program lives in samples/annotate/ (one concept per file); see doc/annotator.md.
#include "annotate/app.hpp"

int main(int argc, char** argv)
{
    return sportpose_annotate::runAnnotator(argc, argv);
}
