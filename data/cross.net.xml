<?xml version="1.0" encoding="UTF-8"?>
<!-- Hand-written test network: a signalised crossing C with arms W, E, N, S and a diagonal
     arm NE. Every turn class of SUMO's `dir` appears once from edge WC (s, l, r, t, L) and
     once more from SC (R). WC has a bus lane; CB is a bus-only edge; CF a footway; edge CS
     lacks type and speed (defaults, warnings). The net origin is UTM 33 (500000, 0), i.e.
     lon 15, lat 0, so lon/lat can be checked by hand. -->
<net version="1.9" junctionCornerDetail="5" limitTurnSpeed="5.50">
    <location netOffset="-500000.00,0.00" convBoundary="-100.00,-100.00,100.00,100.00" origBoundary="14.99,-0.01,15.01,0.01" projParameter="+proj=utm +zone=33 +ellps=WGS84 +datum=WGS84 +units=m +no_defs"/>

    <type id="highway.primary" priority="12" numLanes="2" speed="13.89"/>

    <edge id=":C_0" function="internal">
        <lane id=":C_0_0" index="0" speed="13.89" length="10.00" shape="-5.00,-1.60 5.00,-1.60"/>
    </edge>
    <edge id="WC" from="W" to="C" priority="12" type="highway.primary" name="Westweg">
        <lane id="WC_0" index="0" allow="bus" speed="13.89" length="95.00" shape="-100.00,-4.80 -5.00,-4.80"/>
        <lane id="WC_1" index="1" speed="13.89" length="95.00" shape="-100.00,-1.60 -5.00,-1.60"/>
    </edge>
    <edge id="CW" from="C" to="W" priority="12" type="highway.primary">
        <lane id="CW_0" index="0" speed="13.89" length="95.00" shape="-5.00,1.60 -100.00,1.60"/>
    </edge>
    <edge id="EC" from="E" to="C" priority="7" type="highway.residential">
        <lane id="EC_0" index="0" speed="8.33" length="95.00" shape="100.00,1.60 5.00,1.60"/>
    </edge>
    <edge id="CE" from="C" to="E" priority="7" type="highway.residential_link" shape="0.00,0.00 100.00,0.00">
        <lane id="CE_0" index="0" speed="8.33" length="95.00" shape="5.00,-1.60 100.00,-1.60"/>
    </edge>
    <edge id="NC" from="N" to="C" priority="9" type="highway.tertiary">
        <lane id="NC_0" index="0" speed="11.11" length="95.00" shape="-1.60,100.00 -1.60,5.00"/>
    </edge>
    <edge id="CN" from="C" to="N" priority="9" type="highway.tertiary">
        <lane id="CN_0" index="0" disallow="pedestrian bicycle" speed="11.11" length="95.00" shape="1.60,5.00 1.60,100.00"/>
        <lane id="CN_1" index="1" disallow="pedestrian bicycle" speed="16.67" length="95.00" shape="4.80,5.00 4.80,100.00"/>
    </edge>
    <edge id="SC" from="S" to="C" priority="9" type="highway.tertiary">
        <lane id="SC_0" index="0" speed="11.11" length="95.00" shape="1.60,-100.00 1.60,-5.00"/>
    </edge>
    <edge id="CS" from="C" to="S">
        <lane id="CS_0" index="0" length="95.00" shape="-1.60,-5.00 -1.60,-100.00"/>
    </edge>
    <edge id="CNE" from="C" to="NE" priority="5" type="highway.service">
        <lane id="CNE_0" index="0" speed="5.56" length="134.40" shape="5.00,5.00 100.00,100.00"/>
    </edge>
    <edge id="CB" from="C" to="E" priority="1" type="highway.primary">
        <lane id="CB_0" index="0" allow="bus" speed="13.89" length="95.00" shape="5.00,-8.00 100.00,-8.00"/>
    </edge>
    <edge id="CF" from="C" to="N" priority="1" type="highway.footway">
        <lane id="CF_0" index="0" allow="pedestrian" speed="2.00" length="95.00" shape="8.00,5.00 8.00,100.00"/>
    </edge>

    <junction id="C" type="traffic_light" x="0.00" y="0.00" incLanes="WC_0 WC_1 EC_0 NC_0 SC_0" intLanes=":C_0_0" shape=""/>
    <junction id="W" type="dead_end" x="-100.00" y="0.00" incLanes="CW_0" intLanes="" shape=""/>
    <junction id="E" type="priority" x="100.00" y="0.00" incLanes="CE_0 CB_0" intLanes="" shape=""/>
    <junction id="N" type="dead_end" x="0.00" y="100.00" incLanes="CN_0 CN_1 CF_0" intLanes="" shape=""/>
    <junction id="S" type="dead_end" x="0.00" y="-100.00" incLanes="CS_0" intLanes="" shape=""/>
    <junction id="NE" type="dead_end" x="100.00" y="100.00" incLanes="CNE_0" intLanes="" shape=""/>

    <connection from="WC" to="CE" fromLane="1" toLane="0" via=":C_0_0" dir="s" state="O"/>
    <connection from="WC" to="CE" fromLane="0" toLane="0" dir="s" state="O"/>
    <connection from="WC" to="CN" fromLane="1" toLane="1" dir="l" state="o"/>
    <connection from="WC" to="CS" fromLane="1" toLane="0" dir="r" state="o"/>
    <connection from="WC" to="CW" fromLane="1" toLane="0" dir="t" state="o"/>
    <connection from="WC" to="CNE" fromLane="1" toLane="0" dir="L" state="o"/>
    <connection from="WC" to="CB" fromLane="0" toLane="0" dir="s" state="o"/>
    <connection from="SC" to="CNE" fromLane="0" toLane="0" dir="R" state="o"/>
    <connection from="SC" to="CN" fromLane="0" toLane="0" dir="s" state="o"/>
    <connection from="SC" to="CF" fromLane="0" toLane="0" dir="s" state="o"/>
    <connection from="EC" to="CW" fromLane="0" toLane="0" dir="s" state="o"/>
    <connection from="NC" to="CS" fromLane="0" toLane="0" dir="s" state="o"/>
    <connection from="NC" to="CE" fromLane="0" toLane="0" dir="l" state="o"/>
    <connection from=":C_0" to="CE" fromLane="0" toLane="0" dir="s" state="M"/>
</net>
