<?xml version='1.0'?>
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
</home>