#include "support/MovieRead.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libswscale/swscale.h>
}

#include <cstring>
#include <memory>
#include <stdexcept>

namespace clearview::test {

MovieContents readMovie(const std::string& path) {
    auto fail = [&](const std::string& why) { return std::runtime_error(path + ": " + why); };
    AVFormatContext* raw = nullptr;
    if (avformat_open_input(&raw, path.c_str(), nullptr, nullptr) < 0)
        throw fail("cannot open the movie");
    std::unique_ptr<AVFormatContext, void (*)(AVFormatContext*)> format(
        raw, [](AVFormatContext* f) { avformat_close_input(&f); });
    if (avformat_find_stream_info(format.get(), nullptr) < 0)
        throw fail("no stream information");
    const AVCodec* decoder = nullptr;
    const int index = av_find_best_stream(format.get(), AVMEDIA_TYPE_VIDEO, -1, -1, &decoder, 0);
    if (index < 0 || !decoder)
        throw fail("no video stream");
    const AVStream* stream = format->streams[index];
    std::unique_ptr<AVCodecContext, void (*)(AVCodecContext*)> codec(
        avcodec_alloc_context3(decoder), [](AVCodecContext* c) { avcodec_free_context(&c); });
    avcodec_parameters_to_context(codec.get(), stream->codecpar);
    if (avcodec_open2(codec.get(), decoder, nullptr) < 0)
        throw fail("cannot start the decoder");
    MovieContents m;
    m.width = codec->width;
    m.height = codec->height;
    m.codec = decoder->name;
    m.fps = av_q2d(stream->avg_frame_rate);
    AVPacket* packet = av_packet_alloc();
    AVFrame* frame = av_frame_alloc();
    SwsContext* toRgb = nullptr;
    auto take = [&] {
        render::RgbaImage im;
        im.width = frame->width;
        im.height = frame->height;
        im.pixels.assign(std::size_t(im.width) * std::size_t(im.height) * 4, 255);
        toRgb =
            sws_getCachedContext(toRgb, frame->width, frame->height, AVPixelFormat(frame->format),
                                 frame->width, frame->height, AV_PIX_FMT_RGBA,
                                 SWS_BICUBIC | SWS_ACCURATE_RND, nullptr, nullptr, nullptr);
        uint8_t* dst[1] = {im.pixels.data()};
        const int stride[1] = {im.width * 4};
        sws_scale(toRgb, frame->data, frame->linesize, 0, frame->height, dst, stride);
        if (m.frames == 0)
            m.first = im;
        m.last = std::move(im);
        ++m.frames;
    };
    auto drain = [&] {
        while (avcodec_receive_frame(codec.get(), frame) == 0)
            take();
    };
    while (av_read_frame(format.get(), packet) >= 0) {
        if (packet->stream_index == index && avcodec_send_packet(codec.get(), packet) >= 0)
            drain();
        av_packet_unref(packet);
    }
    avcodec_send_packet(codec.get(), nullptr);
    drain();
    sws_freeContext(toRgb);
    av_frame_free(&frame);
    av_packet_free(&packet);
    return m;
}

}  // namespace clearview::test
