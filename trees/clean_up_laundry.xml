<?xml version="1.0" encoding="UTF-8"?>
<!-- Clean up the laundry: for each colour, approach the clothes on the floor, pick up the
     piece of that colour with a top grasp, carry it to the basket of that colour on the floor
     and drop it in. -->
<root BTCPP_format="4" main_tree_to_execute="CleanUpLaundry">
  <include path="lib/manipulation.xml"/>

  <!-- One piece of clothing from the floor into the basket of its colour. -->
  <BehaviorTree ID="SortOne">
    <Sequence>
      <ApproachTable name="approach the clothes" approach="0.45;0;0" support_min_m="-0.05" support_max_m="0.1" surface_height_m="{floor_m}" scene="{scene}"/>
      <SubTree ID="PickUp" name="pick it up" colour="{colour}" kind="top" max_extent_m="0.25" support_min_m="-0.05" support_max_m="0.1" held="{held}" arm="{arm}"/>
      <MoveBaseRelative name="back away" delta="-0.25;0;0"/>
      <ArmHome name="hold it close" arm="{arm}"/>
      <MoveBase name="go to the basket" goal="{basket_pose}"/>
      <SearchObject scene="{floor}" colour="{colour}" prefer="largest" min_extent_m="0.28" object="{basket}" surface_height_m="{floor_m}" support_min_m="-0.05" support_max_m="0.1" tilt_rad="0.8"/>
      <AlignToObject object="{basket}" scene="{floor}" arm="{arm}"/>
      <SetTorso name="shoulder low over the basket" lift_m="0"/>
      <PutInto held="{held}" container="{basket}" scene="{floor}" surface_height_m="{floor_m}"/>
      <ArmHome arm="auto"/>
    </Sequence>
  </BehaviorTree>

  <BehaviorTree ID="CleanUpLaundry">
    <Sequence>
      <SubTree ID="SortOne" name="the red clothes" colour="red" basket_pose="0.6;-0.7;-1.5708"/>
      <SubTree ID="SortOne" name="the blue clothes" colour="blue" basket_pose="0.6;0.7;1.5708"/>
    </Sequence>
  </BehaviorTree>

  <TreeNodesModel>
    <SubTree ID="SortOne">
      <input_port name="colour" type="Colour">colour of the clothes and of their basket</input_port>
      <input_port name="basket_pose" type="Pose2">where to stand to see the basket (map)</input_port>
    </SubTree>
  </TreeNodesModel>
</root>
