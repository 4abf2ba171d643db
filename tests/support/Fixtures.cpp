#include "support/Fixtures.h"

namespace clearview::test {

render::ViewSettings skinAndBone() {
    render::ViewSettings s;
    render::Layer skin;
    skin.role = render::LayerRole::Context;
    skin.isoHu = -500;
    skin.shader = render::SurfaceShader::Skin;
    skin.color = {0.9f, 0.75f, 0.65f};
    render::Layer bone = skin;
    bone.role = render::LayerRole::Focus;
    bone.isoHu = 200;
    bone.shader = render::SurfaceShader::Bone;
    bone.color = {0.95f, 0.92f, 0.82f};
    s.layers = {skin, bone};
    return s;
}

}  // namespace clearview::test
