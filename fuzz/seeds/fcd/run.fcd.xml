<fcd-export>
<timestep time="0.00">
<vehicle id="v0" x="13.520000" y="52.430000" angle="90.00" type="DEFAULT_VEHTYPE" speed="13.20" pos="5.10" lane="a_0" slope="0.00"/>
<vehicle id="v1" x="13.530000" y="52.431000" speed="1.0"/>
</timestep>
<timestep time="1.00">
<vehicle id="v0" x="13.520200" y="52.430000" angle="90.00" speed="13.40"/>
</timestep>
</fcd-export>
