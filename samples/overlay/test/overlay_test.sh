#!/bin/sh
# This file is part of sportpose. The ctest cases of sportpose_overlay (samples/overlay/CMakeLists.txt):
#   overlay_test.sh CASE
# with OVERLAY, FIXTURE, CHECK (the sample and its two test helpers), FFMPEG and WORK (a scratch folder) in the
# environment. `setup` makes the clips with ffmpeg's lavfi sources (flat colour, on which codec noise is small,
# and a sine tone as AAC audio) and the matching reconstructions and scenes; every other case uses them.
set -u
case_name=$1
cd "$WORK" 2>/dev/null || { [ "$case_name" = setup ] || { echo "no $WORK: run the setup case first"; exit 1; }; }

fail() { echo "FAIL: $*"; exit 1; }

# An error case: exit 2, exactly one stderr line that begins `error:`, nothing left under the output's name.
expect_error() {
    out=$1; shift
    rm -f "$out"*
    "$OVERLAY" "$@" -o "$out" >$case_name.stdout 2>$case_name.stderr
    rc=$?
    echo "exit $rc; stderr:"; cat $case_name.stderr
    [ $rc -eq 2 ] || fail "exit code $rc, expected 2"
    [ "$(wc -l <$case_name.stderr)" -eq 1 ] || fail "stderr is not exactly one line"
    grep -q '^error: ' $case_name.stderr || fail "stderr does not begin with 'error: '"
    [ ! -s $case_name.stdout ] || fail "something on stdout"
    [ -z "$(ls "$out"* 2>/dev/null)" ] || fail "left behind: $(ls "$out"*)"
}

case $case_name in
setup)
    rm -rf "$WORK" && mkdir -p "$WORK" && cd "$WORK" || exit 1
    # 50 frames of 640x360 at 25 fps with audio; the reconstruction covers frames 5..44 only.
    "$FFMPEG" -v error -y -f lavfi -i color=c=0x607080:s=640x360:r=25:d=2 -f lavfi -i sine=frequency=440:duration=2 \
        -c:v libx264 -preset veryfast -pix_fmt yuv420p -c:a aac -shortest flat.mp4 || exit 1
    "$FIXTURE" --size 640 360 --frames 5 44 --keyframe-step 10 -r recon.json -s scene.json || exit 1
    "$FIXTURE" --size 320 240 --frames 0 49 -r recon_320x240.json || exit 1
    # A telephoto camera 3 m up, 50 m away: the horizon is in the picture, a wide grid reaches behind the camera.
    "$FIXTURE" --size 640 360 --frames 5 44 --camera 5 -47 3 4 -r recon_telephoto.json || exit 1
    # The same clip as MPEG-TS cut after 60 % of its bytes (a truncated download); random bytes as a "video".
    "$FFMPEG" -v error -y -i flat.mp4 -c copy -f mpegts flat.ts || exit 1
    head -c $(( $(wc -c <flat.ts) * 6 / 10 )) flat.ts >truncated.ts
    head -c 4096 flat.mp4 >corrupt.mp4 && head -c 60000 /dev/urandom >>corrupt.mp4
    # A file libav opens that has no video: the error comes after the demuxer was set up.
    "$FFMPEG" -v error -y -f lavfi -i sine=frequency=440:duration=1 -c:a aac audio_only.m4a || exit 1
    # A longer clip for the interrupt case, as MPEG-TS fed through a pipe.
    "$FFMPEG" -v error -y -f lavfi -i color=c=0x607080:s=320x240:r=25:d=8 -c:v libx264 -preset veryfast \
        -pix_fmt yuv420p -f mpegts long.ts || exit 1
    "$FIXTURE" --size 320 240 --frames 0 199 -r recon_long.json || exit 1
    # Interlaced (top field first, each field its own instant of a moving test pattern), and PAL-shaped pixels.
    "$FFMPEG" -v error -y -f lavfi -i testsrc=s=640x360:r=50:d=2 -vf tinterlace=mode=interleave_top,setfield=tff \
        -c:v libx264 -preset veryfast -flags +ildct+ilme -x264opts tff=1 -pix_fmt yuv420p interlaced.mp4 || exit 1
    "$FFMPEG" -v error -y -i flat.mp4 -vf setsar=16/15 -c:v libx264 -preset veryfast -pix_fmt yuv420p -an \
        pal_pixels.mp4 || exit 1
    printf '{"format": "sportpose-recon", "version": 1, "image_size": [640, 360], "fps": ' >bad_recon.json
    ls -l
    ;;
drawsAndKeepsFramesAudioAndTimestamps)
    rm -f plain.mp4
    "$OVERLAY" -i flat.mp4 -r recon.json -o plain.mp4 --grid-margin 1 --threads 2 || fail "exit $?"
    "$CHECK" flat.mp4 plain.mp4 recon.json --grid-margin 1 || fail "the output is not what was asked"
    ;;
clipsTheGridBehindTheCamera)
    # Grid lines that pass under the camera must be cut at it: projected whole, their part behind the camera
    # would be mirrored into the sky, which the checker sees as pixels changed away from anything drawn.
    rm -f telephoto.mp4
    "$OVERLAY" -i flat.mp4 -r recon_telephoto.json -o telephoto.mp4 --grid-margin 60 --quiet || fail "exit $?"
    "$CHECK" flat.mp4 telephoto.mp4 recon_telephoto.json --grid-margin 60 || fail "the output is not what was asked"
    ;;
drawsSceneMarks)
    rm -f marks.mp4 nomarks.mp4
    "$OVERLAY" -i flat.mp4 -r recon.json -s scene.json -o marks.mp4 --grid-margin 1 --quiet || fail "exit $?"
    "$CHECK" flat.mp4 marks.mp4 recon.json --grid-margin 1 || fail "the output is not what was asked"
    # The marks are drawn on the key-frames (5, 15, ...) only: frame 5 differs from the output without them.
    "$OVERLAY" -i flat.mp4 -r recon.json -o nomarks.mp4 --grid-margin 1 --quiet || fail "exit $?"
    a=$("$FFMPEG" -v error -i marks.mp4 -vf "select=eq(n\,5)" -vsync 0 -f framemd5 - | grep -v '^#')
    b=$("$FFMPEG" -v error -i nomarks.mp4 -vf "select=eq(n\,5)" -vsync 0 -f framemd5 - | grep -v '^#')
    [ -n "$a" ] || fail "frame 5 not decoded"
    [ "$a" != "$b" ] || fail "key-frame 5 looks the same with and without the scene's marks"
    ;;
deinterlacesAnInterlacedStream)
    # Drawn on interlaced frames the overlay would comb: they are deinterlaced, one frame out per frame in, with
    # the input's timestamps.
    rm -f deinterlaced.mp4
    [ "$("$FFPROBE" -v error -show_entries stream=field_order -of csv=p=0 interlaced.mp4)" = tt ] ||
        fail "the test clip is not interlaced"
    "$OVERLAY" -i interlaced.mp4 -r recon.json -o deinterlaced.mp4 --quiet || fail "exit $?"
    [ "$("$FFPROBE" -v error -show_entries stream=field_order -of csv=p=0 deinterlaced.mp4)" = progressive ] ||
        fail "the output is not progressive"
    a=$("$FFPROBE" -v error -show_entries frame=pts_time -of csv=p=0 interlaced.mp4 | cut -d, -f1 | grep .)
    b=$("$FFPROBE" -v error -show_entries frame=pts_time -of csv=p=0 deinterlaced.mp4 | cut -d, -f1 | grep .)
    [ "$(echo "$a" | wc -l)" -eq 50 ] || fail "the input has $(echo "$a" | wc -l) frames, not 50"
    [ "$a" = "$b" ] || fail "frame count or timestamps differ"
    ;;
warnsWhenThePixelsAreNotTheCameras)
    # A stream of 16:15 pixels drawn with cameras of square pixels: warned, with the scene's fix.
    rm -f pal_out.mp4
    "$OVERLAY" -i pal_pixels.mp4 -r recon.json -o pal_out.mp4 --quiet 2>$case_name.stderr || fail "exit $?"
    cat $case_name.stderr
    grep -q '16:15' $case_name.stderr && grep -q '"pixel_aspect": 1.0666' $case_name.stderr || fail "no warning"
    "$OVERLAY" -i flat.mp4 -r recon.json -o pal_out.mp4 --quiet 2>$case_name.stderr || fail "exit $?"
    [ ! -s $case_name.stderr ] || fail "a warning on square pixels: $(cat $case_name.stderr)"
    ;;
missingVideoIsAnError)
    expect_error missing_out.mp4 -i no_such_video.mp4 -r recon.json
    ;;
sizeMismatchIsAnError)
    expect_error mismatch_out.mp4 -i flat.mp4 -r recon_320x240.json
    grep -q '640x360' $case_name.stderr && grep -q '320x240' $case_name.stderr || fail "the message does not name both sizes"
    ;;
corruptVideoIsAnError)
    expect_error corrupt_out.mp4 -i corrupt.mp4 -r recon.json
    # Random bytes: libav may take them for some container with no video stream, or for none at all.
    head -c 2000 /dev/urandom >noise.mp4
    expect_error corrupt_out.mp4 -i noise.mp4 -r recon.json
    expect_error corrupt_out.mp4 -i audio_only.m4a -r recon.json
    grep -q 'has no video stream' $case_name.stderr || fail "the message does not say there is no video"
    ;;
badReconstructionIsAnError)
    expect_error badrecon_out.mp4 -i flat.mp4 -r bad_recon.json
    expect_error badrecon_out.mp4 -i flat.mp4 -r no_such_recon.json
    expect_error badrecon_out.mp4 -i flat.mp4 -r recon.json -s bad_recon.json
    ;;
badUsageIsAnError)
    expect_error usage_out.mp4 -i flat.mp4
    expect_error usage_out.mp4 -i flat.mp4 -r recon.json --crf lots
    expect_error usage_out.mp4 -i flat.mp4 -r recon.json --codec no_such_codec
    expect_error usage_out.mp4 -i flat.mp4 -r recon.json --bogus
    # Errors after the encoder and the muxer were set up: nothing may be left behind, nothing leak.
    expect_error usage_out.mp4 -i flat.mp4 -r recon.json --preset no_such_preset
    grep -q "invalid preset 'no_such_preset'" $case_name.stderr || fail "the message does not say what x264 said"
    expect_error no_such_folder/usage_out.mp4 -i flat.mp4 -r recon.json
    "$OVERLAY" --help >$case_name.help 2>&1 || fail "--help exits $?"
    grep -q -- '--preset' $case_name.help || fail "--help does not list --preset"
    ;;
truncatedVideoGivesAShorterValidFile)
    rm -f truncated_out.mp4
    "$OVERLAY" -i truncated.ts -r recon.json -o truncated_out.mp4 --grid-margin 1 --quiet 2>$case_name.stderr
    rc=$?
    cat $case_name.stderr
    [ $rc -eq 0 ] || fail "exit $rc"
    # The checker counts the frames the truncated input still has: the output must have exactly those.
    "$CHECK" truncated.ts truncated_out.mp4 recon.json --grid-margin 1 || fail "the output is not what was asked"
    n=$("$FFMPEG" -v error -i truncated_out.mp4 -f null - 2>&1; echo $?)
    [ "$n" = 0 ] || fail "the output does not decode cleanly: $n"
    ;;
interruptGivesAShorterValidFile)
    rm -f interrupted.mp4* feed
    mkfifo feed || exit 1
    # Most of the clip goes into the pipe, which then stays open: the sample waits for more until Ctrl-C.
    head -c $(( $(wc -c <long.ts) * 8 / 10 )) long.ts >part.ts
    ( cat part.ts; sleep 60 ) >feed &
    feeder=$!
    "$OVERLAY" -i feed -r recon_long.json -o interrupted.mp4 --quiet 2>$case_name.stderr &
    pid=$!
    sleep 4
    kill -INT $pid
    wait $pid
    rc=$?
    kill $feeder 2>/dev/null
    cat $case_name.stderr
    [ $rc -eq 130 ] || fail "exit $rc, expected 130"
    grep -q 'interrupted' $case_name.stderr || fail "no word of the interruption"
    frames=$("$FFMPEG" -v error -i interrupted.mp4 -map 0:v -f framemd5 - | grep -vc '^#')
    echo "interrupted output: $frames frames"
    [ "$frames" -gt 0 ] && [ "$frames" -lt 200 ] || fail "$frames frames"
    [ -z "$(ls interrupted.mp4.* 2>/dev/null)" ] || fail "a temporary file is left"
    ;;
*)
    fail "unknown case $case_name"
    ;;
esac
echo "passed: $case_name"
