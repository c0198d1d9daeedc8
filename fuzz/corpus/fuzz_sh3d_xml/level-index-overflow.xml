<home><level id='l' name='L' elevation='0' floorThickness='1' height='1' elevationIndex='1e30'/></home>
