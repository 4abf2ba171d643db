#include "app/common/Movie.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <cmath>

#include "app/common/Export.h"
#include "core/Error.h"
#include "render/Camera.h"

namespace clearview::app {

namespace {

std::string avError(int code) {
    char text[AV_ERROR_MAX_STRING_SIZE] = {};
    av_strerror(code, text, sizeof text);
    return text;
}

}  // namespace

render::ViewSettings orbitFrame(const render::ViewSettings& view, int frame, int frames) {
    render::ViewSettings s = view;
    s.camera.azimuthDeg += 360.0 * frame / std::max(frames, 1);
    return s;
}

void checkMovieRequest(int width, int height, int frames) {
    if (width % 2 != 0 || height % 2 != 0)
        throw UsageError("a movie's width and height must be even (H.264 in 4:2:0), not " +
                         std::to_string(width) + "x" + std::to_string(height));
    if (frames < 1 || frames > kMaxMovieFrames)
        throw UsageError("a movie has from 1 to " + std::to_string(kMaxMovieFrames) +
                         " frames, not " + std::to_string(frames));
}

struct MovieWriter::State {
    std::string path;
    AVFormatContext* format = nullptr;
    AVCodecContext* codec = nullptr;
    AVStream* stream = nullptr;
    SwsContext* scale = nullptr;
    AVFrame* frame = nullptr;
    AVPacket* packet = nullptr;
    bool finishing = false;  // finish() was called: it runs av_write_trailer, once
    bool finished = false;   // and it succeeded
    int64_t next = 0;

    // A movie not finished is dropped (it was written to a temporary), so no trailer is written
    // here: after a failed av_write_trailer (a full disk) a second one crashes in the muxer.
    // avformat_free_context releases what the muxer holds.
    ~State() {
        if (format && format->pb)
            avio_closep(&format->pb);
        avformat_free_context(format);
        avcodec_free_context(&codec);
        sws_freeContext(scale);
        av_frame_free(&frame);
        av_packet_free(&packet);
    }

    // A failed call's reason. The file's own write error (ENOSPC, EFBIG) is kept by the I/O
    // context, and is the reason where there is one.
    void check(int code, const char* what) const {
        if (code < 0)
            throw OutputError(path + ": " + what + " (" + avError(ioError(code)) + ")");
    }
    int ioError(int otherwise = 0) const {
        return format && format->pb && format->pb->error < 0 ? format->pb->error : otherwise;
    }
    // Writes may fail unseen by the muxer (buffered): the I/O context says so.
    void checkWritten(const char* what) const {
        if (const int e = ioError())
            throw OutputError(path + ": " + what + " (" + avError(e) + ")");
    }

    // Sends `f` (nullptr: flush) and writes every packet the encoder has ready.
    void encode(AVFrame* f) {
        check(avcodec_send_frame(codec, f), "the H.264 encoder refused a frame");
        for (;;) {
            const int r = avcodec_receive_packet(codec, packet);
            if (r == AVERROR(EAGAIN) || r == AVERROR_EOF)
                return;
            check(r, "the H.264 encoder failed");
            packet->duration = 1;  // one frame: else the last frame has none, the movie is short
            av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
            packet->stream_index = stream->index;
            check(av_interleaved_write_frame(format, packet), "cannot write the movie");
            checkWritten("cannot write the movie");
        }
    }
};

MovieWriter::MovieWriter(const std::string& path, int width, int height, int fps)
    : state_(std::make_unique<State>()) {
    State& st = *state_;
    st.path = path;
    checkMovieRequest(width, height, 1);
    av_log_set_level(AV_LOG_ERROR);  // not x264's statistics on every run's stderr
    // The container by name, not by the file's extension: the caller writes to a temporary.
    st.check(avformat_alloc_output_context2(&st.format, nullptr, "mp4", path.c_str()),
             "cannot make an MP4 file");
    const AVCodec* h264 = avcodec_find_encoder_by_name("libx264");
    if (!h264)
        h264 = avcodec_find_encoder(AV_CODEC_ID_H264);
    if (!h264)
        throw OutputError(path +
                          ": this FFmpeg has no H.264 encoder (Debian's libavcodec59 "
                          "comes with libx264)");
    st.stream = avformat_new_stream(st.format, nullptr);
    st.codec = avcodec_alloc_context3(h264);
    if (!st.stream || !st.codec)
        throw OutputError(path + ": out of memory for the movie encoder");
    AVCodecContext* c = st.codec;
    c->width = width;
    c->height = height;
    c->time_base = AVRational{1, fps};
    c->framerate = AVRational{fps, 1};
    c->pix_fmt = AV_PIX_FMT_YUV420P;
    c->gop_size = fps;
    // The matrix libswscale converts with by default (BT.601, limited range), said in the file so
    // that players convert back the same way.
    c->color_range = AVCOL_RANGE_MPEG;
    c->colorspace = AVCOL_SPC_SMPTE170M;
    c->color_primaries = AVCOL_PRI_SMPTE170M;
    c->color_trc = AVCOL_TRC_SMPTE170M;
    if (st.format->oformat->flags & AVFMT_GLOBALHEADER)
        c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    av_opt_set(c->priv_data, "crf", "15", 0);  // visually lossless: fine edges and text
    av_opt_set(c->priv_data, "preset", "medium", 0);
    st.check(avcodec_open2(c, h264, nullptr), "cannot start the H.264 encoder");
    st.check(avcodec_parameters_from_context(st.stream->codecpar, c),
             "cannot describe the movie's stream");
    st.stream->time_base = c->time_base;
    st.check(avio_open(&st.format->pb, path.c_str(), AVIO_FLAG_WRITE), "cannot create the file");
    AVDictionary* options = nullptr;
    av_dict_set(&options, "movflags", "+faststart", 0);  // the index first: plays while loading
    const int header = avformat_write_header(st.format, &options);
    av_dict_free(&options);
    st.check(header, "cannot write the movie's header");
    st.frame = av_frame_alloc();
    st.packet = av_packet_alloc();
    if (!st.frame || !st.packet)
        throw OutputError(path + ": out of memory for the movie encoder");
    st.frame->format = c->pix_fmt;
    st.frame->width = width;
    st.frame->height = height;
    st.check(av_frame_get_buffer(st.frame, 0), "out of memory for a movie frame");
    st.scale = sws_getContext(width, height, AV_PIX_FMT_RGB24, width, height, AV_PIX_FMT_YUV420P,
                              SWS_BICUBIC | SWS_ACCURATE_RND, nullptr, nullptr, nullptr);
    if (!st.scale)
        throw OutputError(path + ": cannot convert frames to YUV");
}

MovieWriter::~MovieWriter() = default;

void MovieWriter::addFrame(const render::RgbaImage& image, const std::array<float, 3>& background) {
    State& st = *state_;
    if (image.width != st.codec->width || image.height != st.codec->height)
        throw OutputError(st.path + ": a frame of " + std::to_string(image.width) + "x" +
                          std::to_string(image.height) + " in a movie of " +
                          std::to_string(st.codec->width) + "x" + std::to_string(st.codec->height));
    const std::vector<uint8_t> rgb = flattenOverBackground(image, background);
    st.check(av_frame_make_writable(st.frame), "out of memory for a movie frame");
    const uint8_t* src[1] = {rgb.data()};
    const int stride[1] = {image.width * 3};
    sws_scale(st.scale, src, stride, 0, image.height, st.frame->data, st.frame->linesize);
    st.frame->pts = st.next++;
    st.encode(st.frame);
}

void MovieWriter::finish() {
    State& st = *state_;
    if (st.finished)
        return;
    if (st.finishing)
        throw OutputError(st.path + ": the movie could not be finished");
    st.finishing = true;
    st.encode(nullptr);
    st.check(av_write_trailer(st.format), "cannot finish the movie");
    avio_flush(st.format->pb);
    st.checkWritten("cannot write the movie");
    st.check(avio_closep(&st.format->pb), "cannot close the movie file");
    st.finished = true;
}

void writeOrbitMovie(
    const std::string& path, int width, int height, int frames, const render::ViewSettings& view,
    const Volume& volume, const AnnotationOptions& annotations,
    const std::function<render::RgbaImage(const render::ViewSettings&)>& renderFrame,
    const std::function<bool(double)>& progress) {
    checkMovieRequest(width, height, frames);
    MovieWriter movie(path, width, height);
    for (int i = 0; i < frames; ++i) {
        if (progress && !progress(double(i) / frames))
            throw Cancelled();
        const render::ViewSettings s = orbitFrame(view, i, frames);
        render::RgbaImage image = renderFrame(s);
        if (annotations.any())
            burnAnnotations(image, render::makeCamera(s.camera, volume.grid, width, height), s,
                            volume, annotations);
        movie.addFrame(image, s.background);
    }
    if (progress && !progress(1.0))
        throw Cancelled();
    movie.finish();
}

}  // namespace clearview::app
