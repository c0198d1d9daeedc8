#include "occamview/scene/sh3d_home.h"

#include <gtest/gtest.h>

#include "occamview/core/error.h"

using namespace occamview;

TEST(Sh3dHome, ParsesLevelsWallsRoomsGroupsAndCameras) {
  const std::string xml = R"(<?xml version='1.0'?>
<home version='5500' name='T.sh3d' wallHeight='240.0'>
  <property name='License' value='CC0'/>
  <level id='l1' name='Up' elevation='300' floorThickness='10' height='250' elevationIndex='0'/>
  <level id='l0' name='Down' elevation='0' floorThickness='12' height='280' elevationIndex='0'/>
  <observerCamera attribute='storedCamera' name='C' x='1' y='2' z='150' yaw='0.5' pitch='0.1' fieldOfView='1.2'/>
  <furnitureGroup name='G' level='l1' x='0' y='0' width='1' depth='1' height='1'>
    <pieceOfFurniture catalogId='eTeks#chair' name='Chair' model='m.obj' x='10' y='20' width='40' depth='40' height='90'/>
    <furnitureGroup name='H' visible='false' x='0' y='0' width='1' depth='1' height='1'>
      <light catalogId='eTeks#lamp' name='Lamp' model='l.obj' x='1' y='2' width='1' depth='1' height='1' level='l0'/>
    </furnitureGroup>
  </furnitureGroup>
  <doorOrWindow catalogId='eTeks#door' name='Door' model='d.obj' x='5' y='0' angle='1.5' width='90' depth='10' height='200' wallCutOutOnBothSides='true' modelMirrored='true' color='FF112233'>
    <material name='wood' color='FF445566'/>
  </doorOrWindow>
  <wall id='w0' wallAtEnd='w1' xStart='0' yStart='0' xEnd='100' yEnd='0' thickness='10' heightAtEnd='200' level='l0'/>
  <wall id='w1' wallAtStart='w0' xStart='100' yStart='0' xEnd='100' yEnd='100' thickness='10' arcExtent='0.5' leftSideColor='FF00FF00'/>
  <room name='R' level='l0'><point x='0' y='0'/><point x='100' y='0'/><point x='100' y='100'/></room>
</home>)";
  const sh3d::Home h = sh3d::parseHomeXml(xml, "T.xml");
  EXPECT_EQ(h.licence, "CC0");
  ASSERT_EQ(h.levels.size(), 2u);
  EXPECT_EQ(h.levels[0].id, "l0");  // sorted by elevation
  ASSERT_EQ(h.pieces.size(), 3u);
  EXPECT_EQ(h.pieces[0].name, "Chair");
  EXPECT_EQ(h.pieces[0].level, "l1");  // inherits the group's level
  EXPECT_TRUE(h.pieces[0].visible);
  EXPECT_EQ(h.pieces[1].level, "l0");
  EXPECT_FALSE(h.pieces[1].visible);  // inside an invisible group
  EXPECT_EQ(h.pieces[2].kind, sh3d::PieceKind::kDoorOrWindow);
  EXPECT_TRUE(h.pieces[2].model_mirrored);
  EXPECT_EQ(*h.pieces[2].color, 0xFF112233u);
  EXPECT_EQ(h.pieces[2].materials.at(0).name, "wood");
  EXPECT_EQ(h.pieces[2].index, 2);
  ASSERT_EQ(h.walls.size(), 2u);
  EXPECT_DOUBLE_EQ(*h.walls[0].height_at_end, 200.0);
  EXPECT_DOUBLE_EQ(*h.walls[1].arc_extent, 0.5);
  EXPECT_EQ(h.walls[1].wall_at_start, "w0");
  EXPECT_EQ(h.rooms.at(0).points.size(), 3u);
  EXPECT_EQ(h.cameras.at(0).name, "C");
  EXPECT_DOUBLE_EQ(h.levelElevation("l1"), 300.0);
}

TEST(Sh3dHome, BadInputNamesTheElementAndAttribute) {
  try {
    sh3d::parseHomeXml("<home><wall id='w' xStart='zero' yStart='0' xEnd='1' yEnd='0' thickness='1'/></home>", "bad.xml");
    FAIL();
  } catch (const FormatError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.xml"), std::string::npos);
    EXPECT_NE(m.find("wall"), std::string::npos);
    EXPECT_NE(m.find("xStart"), std::string::npos);
  }
  EXPECT_THROW(sh3d::parseHomeXml("<home><wall", "x.xml"), FormatError);
  EXPECT_THROW(sh3d::parseHomeXml("<house/>", "x.xml"), FormatError);
  EXPECT_THROW(sh3d::parseHomeXml("<home><room level='nope'><point x='0' y='0'/></room></home>", "x.xml"), FormatError);
  EXPECT_THROW(
      sh3d::parseHomeXml("<home><pieceOfFurniture name='p' x='0' y='0' width='1' depth='1' height='1'/></home>", "x.xml"),
      FormatError);  // no model
  // An elevationIndex beyond int's range (a fuzz finding: it was cast from double unchecked).
  for (const char* idx : {"1e30", "0.5", "99999999999", "x"}) {
    EXPECT_THROW(sh3d::parseHomeXml(std::string("<home><level id='l' name='L' elevation='0' floorThickness='1' "
                                                "height='1' elevationIndex='") +
                                        idx + "'/></home>",
                                    "x.xml"),
                 FormatError)
        << idx;
  }
}
